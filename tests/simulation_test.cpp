// Whole-scene checks: static equilibrium, grid refinement, pins, scripted motion, contact,
// tearing, blow-up detection.
#include "helpers.h"

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <algorithm>
#include <cmath>

namespace drape::test {
namespace {

// The hanging scene at n x n with substeps scaled to the spacing (the explicit stability limit
// shrinks with it), extra air drag so that it settles in `seconds`.
Settings hanging(int n, double seconds) {
  const int substeps = substeps_for_grid(load_scene("hanging"), n);
  return load_scene("hanging", {{"cloth.grid", fmt::format("[{}, {}]", n, n)},
                                {"simulation.substeps", std::to_string(substeps)},
                                {"simulation.duration", fmt::format("{}", seconds)},
                                {"material.drag", "1.2"}});
}

// Settings that keep each solver stable and quick on the shipped scenes: the implicit solver
// takes large steps, XPBD small ones with one iteration.
std::vector<Override> with_solver(const std::string& solver, std::vector<Override> more = {}) {
  more.push_back({"simulation.solver", solver});
  if (solver == "implicit-euler") {
    more.push_back({"simulation.substeps", "2"});
    more.push_back({"simulation.cg_tolerance", "1e-4"});
  } else if (solver == "xpbd") {
    more.push_back({"simulation.substeps", "20"});
  }
  return more;
}

// Explicit Euler gains energy in every undamped mode: it survives only short, gentle runs.
const std::vector<std::string> kStableSolvers = {"symplectic-euler", "verlet", "implicit-euler",
                                                 "xpbd"};

void run_frames(Simulation& sim, int frames) {
  for (int f = 0; f < frames; ++f) sim.advance_frame();
}

TEST(Hanging, PinReactionEqualsTheWeightAtRest) {
  Simulation sim(hanging(20, 4.0));
  run_frames(sim, sim.settings().simulation.frame_count());
  const FrameStats s = sim.stats();
  EXPECT_LT(s.kinetic, 1e-6);  // at rest
  const Vec3 reaction = sim.pin_reaction();
  const double weight = sim.model().total_mass * 9.81;
  EXPECT_NEAR(reaction.y(), weight, 0.01 * weight);
  EXPECT_NEAR(reaction.x(), 0.0, 0.01 * weight);
  EXPECT_NEAR(reaction.z(), 0.0, 0.01 * weight);
}

// Sag: how far the lowest point hangs below the pins.
double static_sag(int n) {
  Simulation sim(hanging(n, 3.0));
  run_frames(sim, sim.settings().simulation.frame_count());
  EXPECT_LT(sim.stats().kinetic, 1e-5) << n;
  const auto& y = sim.state().y;
  return sim.settings().cloth.center.y() - *std::min_element(y.begin(), y.end());
}

TEST(Hanging, StaticSagAgreesAcrossGridRefinement) {
  const double s35 = static_sag(35), s70 = static_sag(70);
  EXPECT_NEAR(s35 / s70, 1.0, 0.05) << s35 << " " << s70;
  if (!kSanitized) {
    const double s140 = static_sag(140);
    EXPECT_NEAR(s140 / s70, 1.0, 0.05) << s140 << " " << s70;
  }
  EXPECT_GT(s70, 0.9);  // it does hang: about the sheet's length below the pins
}

TEST(Pins, StayExactlyPut) {
  for (const std::string& solver : kStableSolvers) {
    std::vector<Override> sets = {{"cloth.grid", "[20, 20]"}, {"material.drag", "1.2"}};
    if (solver != "implicit-euler" && solver != "xpbd")
      sets.push_back({"simulation.substeps", "23"});
    Simulation sim(load_scene("hanging", with_solver(solver, sets)));
    const std::vector<std::int32_t> pinned = sim.kinematics().pinned;
    ASSERT_EQ(pinned.size(), 2u);
    run_frames(sim, 30);
    for (std::int32_t p : pinned) {
      EXPECT_EQ(sim.state().x[p], sim.model().rest_x[p]) << solver;
      EXPECT_EQ(sim.state().y[p], sim.model().rest_y[p]) << solver;
      EXPECT_EQ(sim.state().z[p], sim.model().rest_z[p]) << solver;
    }
  }
}

TEST(Motion, ScriptedCornerMovesExactlyAsAsked) {
  for (const std::string& solver : kStableSolvers) {
    std::vector<Override> sets = {{"cloth.grid", "[15, 15]"}};
    if (solver != "implicit-euler" && solver != "xpbd")
      sets.push_back({"simulation.substeps", "20"});
    Settings s = load_scene("corner", with_solver(solver, sets));
    Simulation sim(s);
    const MotionSettings& motion = s.motions[0];
    const std::int32_t p = sim.kinematics().motions[0].particles[0];
    const Vec3 start(sim.model().rest_x[p], sim.model().rest_y[p], sim.model().rest_z[p]);
    const auto at = [&] { return Vec3(sim.state().x[p], sim.state().y[p], sim.state().z[p]); };
    // Before the motion starts the (pinned) corner has not moved at all.
    while (sim.state().time < motion.start - 1e-9) sim.advance_frame();
    EXPECT_EQ(at(), start) << solver;
    // Halfway and after the end: displacement = speed * elapsed * direction.
    while (sim.state().time < 0.5 * (motion.start + motion.end) - 1e-9) sim.advance_frame();
    const double halfway = sim.state().time - motion.start;
    EXPECT_LT((at() - start - motion.speed * halfway * motion.direction).norm(), 1e-9) << solver;
    while (sim.state().time < motion.end + 0.5) sim.advance_frame();
    const Vec3 expected = start + motion.speed * (motion.end - motion.start) * motion.direction;
    EXPECT_LT((at() - expected).norm(), 1e-9) << solver;
  }
}

TEST(Contact, DrapeSceneNeverEndsAStepInsideACollider) {
  for (const std::string& solver : kStableSolvers) {
    std::vector<Override> small;
    if (kSanitized) {
      small.push_back({"cloth.grid", "[35, 35]"});
      small.push_back({"simulation.duration", "2.5"});  // lands on the sphere and the ground
      if (solver != "implicit-euler" && solver != "xpbd")
        small.push_back({"simulation.substeps", "40"});
    }
    Simulation sim(load_scene("report", with_solver(solver, small)));
    const int frames = sim.settings().simulation.frame_count();
    std::size_t worst = 0, touching = 0;
    for (int f = 0; f < frames; ++f) {
      for (int i = 0; i < sim.resolved().substeps; ++i) {
        sim.step();
        worst = std::max(worst, sim.count_penetrations());
      }
    }
    EXPECT_EQ(worst, 0u) << solver;
    // The check is not vacuous: the cloth did come to rest on the sphere.
    const ColliderSettings& sphere = sim.settings().colliders[0];
    for (std::size_t i = 0; i < sim.model().particle_count; ++i) {
      const Vec3 x(sim.state().x[i], sim.state().y[i], sim.state().z[i]);
      if ((x - sphere.center).norm() < sphere.radius + 2 * sphere.thickness) ++touching;
    }
    EXPECT_GT(touching, kSanitized ? 25u : 100u) << solver;
    EXPECT_LT(sim.stats().kinetic, 0.01) << solver;  // and came to rest there
  }
}

TEST(Contact, FrictionHoldsOnAFlatPlaneAndFrictionlessSlides) {
  // A small patch resting on the ground, pushed sideways at 1 m/s: Coulomb friction with
  // mu = 0.5 stops it after v^2 / (2 mu g) = 0.102 m; frictionless it keeps going.
  for (double mu : {0.0, 0.5}) {
    Settings s = load_scene_text(fmt::format(R"(
[simulation]
duration = 1.0
substeps = 100
[cloth]
grid = [5, 5]
size = [0.1, 0.1]
center = [0.0, 0.005, 0.0]
[material]
drag = 0.0
damping = 0.0
[[collider]]
type = "plane"
friction = {}
thickness = 0.005
)",
                                             mu),
                                 "friction.toml", "friction", "");
    Simulation sim(s);
    for (std::size_t i = 0; i < sim.model().particle_count; ++i) sim.mutable_state().vx[i] = 1.0;
    run_frames(sim, 60);
    double mean_x = 0.0;
    for (double x : sim.state().x) mean_x += x / double(sim.state().x.size());
    if (mu == 0.0)
      EXPECT_NEAR(mean_x, 1.0, 0.01);
    else
      EXPECT_NEAR(mean_x, 1.0 / (2 * mu * 9.81), 0.01);
  }
}

// The report's rule on the tear scene: its [tearing] section swapped for a force threshold.
Settings threshold_tear(std::vector<Override> more) {
  std::vector<Override> o = {{"cloth.grid", "[35, 35]"}, {"simulation.substeps", "40"}};
  o.insert(o.end(), more.begin(), more.end());
  return load_scene_text(
      "[simulation]\nduration = 3.0\nfps = 60\nsubsteps = 80\n"
      "[cloth]\ngrid = [70, 70]\nsize = [1.0, 1.0]\ncenter = [0.0, 1.5, 0.0]\n"
      "u_axis = [1.0, 0.0, 0.0]\nv_axis = [0.0, -1.0, 0.0]\n[material]\ndrag = 0.1\n"
      "[[pin]]\nselect = \"edge:top\"\n"
      "[[motion]]\nselect = \"edge:bottom\"\ndirection = [0.0, -1.0, 0.0]\nspeed = 0.25\n"
      "start = 0.2\nend = 2.0\n[tearing]\nmax_force = 1.0\n",
      "threshold-tear.toml", "threshold-tear", "", o);
}

TEST(Tearing, ThresholdRuleBreaksSprings) {
  Simulation sim(threshold_tear({}));
  run_frames(sim, sim.settings().simulation.frame_count());
  EXPECT_GT(sim.stats().broken_springs, 100u);
  EXPECT_LT(intact_triangle_count(sim.model(), sim.state()), sim.model().triangles.size() / 3);
}

TEST(Tearing, HugeThresholdBreaksNone) {
  Simulation sim(threshold_tear({{"tearing.max_force", "1e9"}}));
  double max_strain = 0.0;
  for (int f = 0; f < sim.settings().simulation.frame_count(); ++f) {
    sim.advance_frame();
    max_strain = std::max(max_strain, sim.stats().max_strain);
  }
  EXPECT_EQ(sim.stats().broken_springs, 0u);
  EXPECT_GT(max_strain, 0.2);  // the sheet was pulled hard all the same
}

TEST(BlowUp, IsDetectedAndNamesTheFrame) {
  Simulation sim(load_scene("hanging", {{"simulation.substeps", "2"}}));
  try {
    run_frames(sim, 600);
    FAIL() << "a step 40 times too large did not blow up";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kBlowUp);
    const std::string m = e.what();
    EXPECT_NE(m.find("blew up at frame"), std::string::npos) << m;
    EXPECT_NE(m.find("substeps"), std::string::npos) << m;
  }
}

TEST(Mass, IsTheDensityTimesTheArea) {
  const Simulation sim(load_scene("drape"));
  EXPECT_NEAR(sim.model().total_mass,
              0.2 * sim.settings().cloth.width * sim.settings().cloth.height, 1e-12);
}

}  // namespace
}  // namespace drape::test

namespace drape::test {
namespace {

TEST(Motion, OverlappingMotionsOnOneParticleAddUp) {
  const Settings s = load_scene_text(R"(
[simulation]
substeps = 30
[cloth]
grid = [6, 6]
size = [0.5, 0.5]
[[pin]]
select = "corner:top-left"
[[motion]]
select = "corner:top-left"
direction = [1, 0, 0]
speed = 0.2
start = 0.1
end = 0.6
[[motion]]
select = "corner:top-left"
direction = [0, 0, 1]
speed = 0.1
start = 0.3
end = 0.5
)",
                                     "two-motions.toml", "two-motions", "");
  Simulation sim(s);
  const Vec3 start(sim.model().rest_x[0], sim.model().rest_y[0], sim.model().rest_z[0]);
  for (int f = 0; f < 60; ++f) sim.advance_frame();
  const Vec3 at(sim.state().x[0], sim.state().y[0], sim.state().z[0]);
  EXPECT_LT((at - start - Vec3(0.2 * 0.5, 0.0, 0.1 * 0.2)).norm(), 1e-9)
      << (at - start).transpose();
}

}  // namespace
}  // namespace drape::test

namespace drape::test {
namespace {

// The parallel passes write disjoint particles and sum in a fixed order: the same bits for any
// thread count, for every solver.
TEST(Determinism, OneAndTwoThreadsGiveIdenticalBits) {
  for (const std::string& solver : solver_names()) {
    std::vector<double> result[2];
    for (int threads : {1, 2}) {
      // Explicit Euler gains energy in every undamped mode and blows up once the sheet hits the
      // sphere (frame ~16): compare it over the free fall only.
      const int frames = solver == "explicit-euler" ? 12 : kSanitized ? 18 : 30;
      std::vector<Override> o = {{"simulation.threads", std::to_string(threads)}};
      if (kSanitized) {  // the sanitizer build: a 35 x 35 sheet, its substeps scaled alike
        o.push_back({"cloth.grid", "[35, 35]"});
        if (solver != "implicit-euler" && solver != "xpbd")
          o.push_back({"simulation.substeps", "40"});
      }
      Simulation sim(load_scene("report", with_solver(solver, o)));
      for (int f = 0; f < frames; ++f) sim.advance_frame();
      const State& s = sim.state();
      for (const auto* v : {&s.x, &s.y, &s.z, &s.vx, &s.vy, &s.vz})
        result[threads - 1].insert(result[threads - 1].end(), v->begin(), v->end());
    }
    ASSERT_EQ(result[0].size(), result[1].size());
    EXPECT_TRUE(result[0] == result[1]) << solver;  // exact equality, not a tolerance
  }
}

}  // namespace
}  // namespace drape::test
