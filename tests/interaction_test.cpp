// The library calls the viewer makes: pick, grab, pin, move, continue_from. The viewer only
// turns mouse and keys into these, so they are checked here with numbers.
#include "helpers.h"

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <cmath>

namespace drape::test {
namespace {

// A 1 m sheet of 15 x 15 particles hanging from its top row, in the x-y plane.
Settings hanging_sheet(const std::string& solver) {
  std::vector<Override> sets = {{"cloth.grid", "[15, 15]"}, {"simulation.solver", solver}};
  if (solver == "implicit-euler") sets.push_back({"simulation.substeps", "2"});
  if (solver == "xpbd") sets.push_back({"simulation.substeps", "20"});
  if (solver == "symplectic-euler") sets.push_back({"simulation.substeps", "20"});
  return load_scene_text(R"(
[cloth]
grid = [15, 15]
size = [1.0, 1.0]
center = [0, 1, 0]
u_axis = [1, 0, 0]
v_axis = [0, -1, 0]
[material]
drag = 1.0
[[pin]]
select = "row:0"
)",
                         "sheet.toml", "sheet", "", sets);
}

Vec3 position(const Simulation& sim, std::int32_t p) {
  const State& s = sim.state();
  return Vec3(s.x[std::size_t(p)], s.y[std::size_t(p)], s.z[std::size_t(p)]);
}

TEST(Interaction, PickFindsTheParticleUnderARay) {
  const Simulation sim(hanging_sheet("symplectic-euler"));
  Vec3 hit;
  // The sheet spans x, y in [-0.5, 0.5] x [0.5, 1.5] at z = 0; spacing 1/14 m.
  const std::int32_t p = sim.pick(Vec3(0.21, 0.93, 3.0), Vec3(0, 0, -1), &hit);
  ASSERT_GE(p, 0);
  EXPECT_NEAR(hit.z(), 0.0, 1e-12);
  EXPECT_NEAR(hit.x(), 0.21, 1e-12);
  EXPECT_LT((position(sim, p) - Vec3(0.21, 0.93, 0.0)).norm(), 0.5 / 14.0 * std::sqrt(2.0));
  EXPECT_EQ(sim.pick(Vec3(0.8, 0.93, 3.0), Vec3(0, 0, -1)), -1);  // beside the sheet
  EXPECT_EQ(sim.pick(Vec3(0.2, 0.9, 3.0), Vec3(0, 0, 1)), -1);    // looking away
}

TEST(Interaction, GrabPullsAParticleToTheCursorWithEverySolver) {
  for (const std::string solver : {"symplectic-euler", "implicit-euler", "xpbd"}) {
    Simulation sim(hanging_sheet(solver));
    const std::int32_t corner = 14 * 15;  // bottom-left
    const Vec3 target = position(sim, corner) + Vec3(0.0, 0.3, 0.4);
    sim.grab(corner, target);
    for (int f = 0; f < 120; ++f) sim.advance_frame();
    // Held, not hung on a soft spring: on the target however much cloth it carries.
    EXPECT_LT((position(sim, corner) - target).norm(), 1e-6) << solver;
    sim.release();
    EXPECT_EQ(sim.grabbed(), -1);
    for (int f = 0; f < 60; ++f) sim.advance_frame();
    EXPECT_GT((position(sim, corner) - target).norm(), 0.1) << solver << ": released, it falls";
  }
}

TEST(Interaction, UnpinnedSheetFallsFreelyAndAPinHoldsMidAir) {
  Simulation sim(hanging_sheet("symplectic-euler"));
  const double y0 = position(sim, 7).y();  // top row, middle
  for (std::int32_t p = 0; p < 15; ++p) sim.set_pinned(p, false);
  EXPECT_FALSE(sim.is_pinned(7));
  EXPECT_TRUE(sim.kinematics().pinned.empty());
  for (int f = 0; f < 12; ++f) sim.advance_frame();  // 0.2 s
  // Free fall against linear drag: y'' = -g - b y', b = drag / density = 5 /s, from rest.
  const double b = 1.0 / 0.2, t = 0.2;
  const double fall = y0 - position(sim, 7).y();
  EXPECT_NEAR(fall, 9.81 / b * (t - (1.0 - std::exp(-b * t)) / b), 2e-3);
  sim.set_pinned(7, true);
  const Vec3 held = position(sim, 7);
  for (int f = 0; f < 12; ++f) sim.advance_frame();
  EXPECT_EQ(position(sim, 7), held);
  EXPECT_THROW(sim.set_pinned(10000, true), Error);
}

// Gravity changed during a run acts from the next step on (the lab loads a Cusick specimen so):
// a free sheet without drag gains momentum M (g1 t1 + g2 t2) exactly, its springs adding none.
TEST(Interaction, GravityChangedDuringARunActsFromTheNextStep) {
  Simulation sim(load_scene_text("[cloth]\ngrid = [9, 9]\nsize = [1.0, 1.0]\n", "free.toml", "free",
                                 "", {{"material.drag", "0"}, {"simulation.substeps", "10"}}));
  const Vec3 g1(0.0, -9.81, 0.0), g2(2.0, -4.0, 1.0);
  const double frame = 1.0 / sim.settings().simulation.fps;
  for (int f = 0; f < 6; ++f) sim.advance_frame();
  sim.set_gravity(g2);
  EXPECT_EQ(sim.resolved().gravity, g2);
  EXPECT_EQ(sim.settings().simulation.gravity, g1);  // the settings stay as the scene was read
  for (int f = 0; f < 4; ++f) sim.advance_frame();
  const State& s = sim.state();
  Vec3 momentum = Vec3::Zero();
  double mass = 0.0;
  for (std::size_t i = 0; i < s.x.size(); ++i) {
    momentum += sim.model().mass[i] * Vec3(s.vx[i], s.vy[i], s.vz[i]);
    mass += sim.model().mass[i];
  }
  EXPECT_LT((momentum / mass - (6.0 * frame * g1 + 4.0 * frame * g2)).norm(), 1e-9);
  EXPECT_THROW(sim.set_gravity(Vec3(0.0, std::nan(""), 0.0)), Error);
  EXPECT_EQ(sim.resolved().gravity, g2);
}

// A pin added at run time is a pin as the scene writes it: the model is re-baked for it (the
// bending elements half inside the clamp stiffened) and so is the solver (XPBD's tethers), so
// the run matches the scene's to rounding. Two rows are held, so the column angle springs that
// start in the clamp are stiffened.
TEST(Interaction, APinAddedAtRunTimeActsAsAPinFromTheScene) {
  for (const std::string solver : {"symplectic-euler", "xpbd"}) {
    Settings scene = hanging_sheet(solver);
    scene.pins[0].select = {"row:0", "row:1"};
    scene.simulation.tethers = solver == "xpbd";
    Settings bare = scene;
    bare.pins.clear();
    Simulation from_scene(scene), edited(bare);
    const std::vector<std::int32_t> held = from_scene.kinematics().pinned;
    ASSERT_EQ(held.size(), 30u);
    for (std::int32_t p : held) edited.set_pinned(p, true);
    EXPECT_EQ(edited.kinematics().pinned, held);
    const Model &a = from_scene.model(), &b = edited.model();
    const Model free = build_model(bare);
    int stiffened = 0;
    for (std::size_t k = 0; k < a.angles.size(); ++k) {
      EXPECT_NEAR(b.angles.stiffness[k], a.angles.stiffness[k], 1e-12 * a.angles.stiffness[k]);
      stiffened += a.angles.stiffness[k] != free.angles.stiffness[k];
    }
    EXPECT_EQ(stiffened, 15) << "the column springs from row 0 to row 2";
    for (std::size_t k = 0; k < a.hinges.size(); ++k)
      EXPECT_NEAR(b.hinges.stiffness[k], a.hinges.stiffness[k], 1e-12 * a.hinges.stiffness[k]);
    for (int f = 0; f < 20; ++f) from_scene.advance_frame(), edited.advance_frame();
    double gap = 0.0;
    for (std::size_t i = 0; i < a.particle_count; ++i)
      gap = std::max(
          gap, (position(edited, std::int32_t(i)) - position(from_scene, std::int32_t(i))).norm());
    EXPECT_LT(gap, 1e-9) << solver;
    EXPECT_GT(from_scene.state().y[a.particle_count - 1], 0.0) << solver << ": it hangs";
  }
}

TEST(Interaction, MoveCarriesTheSelectionExactly) {
  Simulation sim(hanging_sheet("implicit-euler"));
  const std::vector<std::int32_t> top = sim.kinematics().pinned;
  const Vec3 start = position(sim, top[3]);
  sim.move(top, Vec3(0.5, 0.0, 0.0), 0.2);
  for (int f = 0; f < 30; ++f) sim.advance_frame();  // 0.5 s: moved for 0.2 s, then held
  EXPECT_LT((position(sim, top[3]) - start - Vec3(0.1, 0.0, 0.0)).norm(), 1e-9);
  EXPECT_THROW(sim.move({-1}, Vec3(1, 0, 0), 1.0), Error);
}

TEST(Interaction, ContinueFromKeepsTheStateAcrossNewSettings) {
  Simulation a(hanging_sheet("symplectic-euler"));
  for (int f = 0; f < 20; ++f) a.advance_frame();
  a.set_pinned(0, false);
  Settings softer = hanging_sheet("symplectic-euler");
  softer.material.stretch_warp = softer.material.stretch_weft = 200.0;
  Simulation b(softer);
  ASSERT_TRUE(b.continue_from(a));
  EXPECT_EQ(b.state().x, a.state().x);
  EXPECT_EQ(b.state().vy, a.state().vy);
  EXPECT_DOUBLE_EQ(b.state().time, a.state().time);
  EXPECT_EQ(b.frame(), a.frame());
  EXPECT_FALSE(b.is_pinned(0));
  EXPECT_TRUE(b.is_pinned(1));
  b.advance_frame();  // and it runs on from there
  EXPECT_NEAR(b.state().time, 21.0 / 60.0, 1e-12);
  Settings other = hanging_sheet("symplectic-euler");
  other.cloth.nu = 10;
  Simulation c(other);
  EXPECT_FALSE(c.continue_from(a));  // another cloth: nothing taken
  EXPECT_EQ(c.frame(), 0);
}

}  // namespace
}  // namespace drape::test
