// Contact with colliders: shapes against closed forms, friction against Coulomb's law on an
// incline, a spinning sphere dragging cloth, a table mesh checked by an independent
// inside/outside test, and a fast sheet against a thin board.
#include "helpers.h"

#include "collision/collider.h"
#include "io/assets.h"
#include "io/obj_reader.h"

#include <gtest/gtest.h>
#include <cmath>
#include <numbers>
#include <random>

namespace drape::test {
namespace {

using detail::ColliderSet;

constexpr double kTheta = 20.0 * std::numbers::pi / 180.0;

// Mean velocity down the incline's slope (m/s) of the incline scene's cloth.
double slope_speed(const Simulation& sim) {
  const Vec3 down(std::cos(kTheta), -std::sin(kTheta), 0.0);
  const State& s = sim.state();
  double sum = 0.0, mass = 0.0;
  for (std::size_t i = 0; i < s.x.size(); ++i) {
    const double m = sim.model().mass[i];
    sum += m * down.dot(Vec3(s.vx[i], s.vy[i], s.vz[i]));
    mass += m;
  }
  return sum / mass;
}

Vec3 centre_of_mass(const Simulation& sim) {
  const State& s = sim.state();
  Vec3 sum = Vec3::Zero();
  double mass = 0.0;
  for (std::size_t i = 0; i < s.x.size(); ++i) {
    const double m = sim.model().mass[i];
    sum += m * Vec3(s.x[i], s.y[i], s.z[i]);
    mass += m;
  }
  return sum / mass;
}

// The cloth's acceleration down the slope (m/s^2): its mean slope speed from t = 0.5 s to
// t = 1.5 s, once the landing has settled.
double slide_acceleration(Simulation& sim) {
  for (int f = 0; f < 30; ++f) sim.advance_frame();  // t = 0.5 s
  const double v1 = slope_speed(sim), t1 = sim.state().time;
  for (int f = 0; f < 60; ++f) sim.advance_frame();  // t = 1.5 s
  return (slope_speed(sim) - v1) / (sim.state().time - t1);
}

// Substeps and iterations that keep each solver stable on the incline patch.
std::vector<Override> incline_settings(const std::string& solver, double friction) {
  std::vector<Override> o = {{"simulation.solver", solver},
                             {"collider.0.friction", fmt::format("{}", friction)}};
  if (solver == "implicit-euler") o.push_back({"simulation.substeps", "4"});
  if (solver == "xpbd") o.push_back({"simulation.substeps", "10"});
  if (solver == "explicit-euler") o.push_back({"simulation.substeps", "1600"});  // it gains energy
  return o;
}

TEST(Incline, SlidesAtGSinThetaMinusMuCosTheta) {
  const double mu = 0.2, g = 9.81;
  const double expected = g * (std::sin(kTheta) - mu * std::cos(kTheta));  // 1.512 m/s^2
  for (const std::string& solver : solver_names()) {
    if (kSanitized && solver == "explicit-euler") continue;  // 1600 substeps: release only
    Simulation sim(load_scene("incline", incline_settings(solver, mu)));
    EXPECT_NEAR(slide_acceleration(sim), expected, 0.03 * expected) << solver;
    EXPECT_EQ(sim.stats().collider_penetrations, 0u) << solver;
  }
}

// Friction inside the backward Euler solvers' solve at their large steps: one step a frame, and
// their own choice (substeps = "auto"). Implicit Euler's is exact once its friction is
// re-evaluated at the end-of-step slip (linearised about the step's starting slip, mu J |v_t'|
// / |v_t| gave 1.453 m/s^2 at one step a frame, -3.9 %); the projective solver's is in its
// residual, exact at any step once converged.
TEST(Incline, BackwardEulerSolversSlideWithinOnePercentAtLargeSteps) {
  const double mu = 0.2, g = 9.81;
  const double expected = g * (std::sin(kTheta) - mu * std::cos(kTheta));
  for (const char* solver : {"implicit-euler", "projective"})
    for (const char* substeps : {"1", "auto"}) {
      Simulation sim(load_scene("incline", {{"simulation.solver", solver},
                                            {"simulation.substeps", substeps},
                                            {"collider.0.friction", fmt::format("{}", mu)}}));
      EXPECT_NEAR(slide_acceleration(sim), expected, 0.01 * expected)
          << solver << ", " << substeps << " substeps";
    }
}

TEST(Incline, AboveTanThetaItSticks) {
  for (const std::string& solver : solver_names()) {
    if (kSanitized && solver == "explicit-euler") continue;
    Simulation sim(load_scene("incline", incline_settings(solver, 0.45)));
    const Vec3 start = centre_of_mass(sim);
    for (int f = 0; f < 120; ++f) sim.advance_frame();  // 2 s
    const Vec3 d = centre_of_mass(sim) - start;
    const Vec3 down(std::cos(kTheta), -std::sin(kTheta), 0.0);
    EXPECT_LT(std::abs(d.dot(down)), 0.002) << solver << ": slipped " << d.dot(down) << " m";
  }
}

TEST(Incline, WithoutFrictionItSlidesFreely) {  // the same measurement can fail
  Simulation sim(load_scene("incline", incline_settings("symplectic-euler", 0.0)));
  for (int f = 0; f < 60; ++f) sim.advance_frame();
  EXPECT_NEAR(slope_speed(sim) / sim.state().time, 9.81 * std::sin(kTheta), 0.1);
}

// Angular speed (rad/s) of the cloth about the vertical axis through the origin: L_y / I_y.
double spin(const Simulation& sim) {
  const State& s = sim.state();
  double L = 0.0, I = 0.0;
  for (std::size_t i = 0; i < s.x.size(); ++i) {
    const double m = sim.model().mass[i];
    L += m * (s.z[i] * s.vx[i] - s.x[i] * s.vz[i]);
    I += m * (s.x[i] * s.x[i] + s.z[i] * s.z[i]);
  }
  return L / I;
}

double spin_after(double friction, double seconds) {
  Simulation sim(
      load_scene("rotating-sphere", {{"cloth.grid", kSanitized ? "[13, 13]" : "[21, 21]"},
                                     {"simulation.substeps", "120"},
                                     {"collider.0.friction", fmt::format("{}", friction)},
                                     {"collider.0.static_friction", "0.5"}}));
  const int frames = int(seconds * 60.0);
  for (int f = 0; f < frames; ++f) sim.advance_frame();
  EXPECT_EQ(sim.stats().collider_penetrations, 0u);
  return spin(sim);
}

TEST(RotatingSphere, FrictionTurnsTheClothWithTheSphere) {
  const double omega = 3.0;  // rad/s, the scene's sphere (about y, counter-clockwise from +y)
  const double seconds = kSanitized ? 2.0 : 4.0;
  const double with = spin_after(0.4, seconds), without = spin_after(0.0, seconds);
  // Measured at 21 x 21 (and 31 x 31), 3 s after the start: 3.00 (3.00) rad/s with
  // friction 0.4, -0.004 (-0.006) rad/s without.
  EXPECT_GT(with, 0.9 * omega);
  EXPECT_LT(with, 1.05 * omega);
  EXPECT_LT(std::abs(without), 0.02 * omega);
}

// Winding number of a closed triangle mesh about p (van Oosterom & Strackee 1983 solid
// angles): 1 inside, 0 outside. Independent of the collider's distance query.
double winding_number(const detail::TriangleMesh& mesh, const Vec3& p) {
  double total = 0.0;
  for (std::size_t t = 0; t < mesh.triangles.size(); t += 3) {
    const Vec3 a = mesh.positions[mesh.triangles[t]] - p,
               b = mesh.positions[mesh.triangles[t + 1]] - p,
               c = mesh.positions[mesh.triangles[t + 2]] - p;
    const double la = a.norm(), lb = b.norm(), lc = c.norm();
    total += 2.0 * std::atan2(a.dot(b.cross(c)),
                              la * lb * lc + a.dot(b) * lc + b.dot(c) * la + c.dot(a) * lb);
  }
  return total / (4.0 * std::numbers::pi);
}

TEST(Table, NoParticleEverInsideTheTableMesh) {
  const detail::TriangleMesh table =
      detail::parse_obj(detail::read_asset("", "../assets/table.obj", "test"), "table.obj");
  std::vector<Override> o;
  if (kSanitized) o = {{"cloth.grid", "[27, 21]"}, {"simulation.duration", "0.8"}};
  Simulation sim(load_scene("table", o));
  std::size_t inside = 0, over_edge = 0;
  for (int f = 0; f < sim.settings().simulation.frame_count(); ++f) {
    sim.advance_frame();
    const State& s = sim.state();
    for (std::size_t i = 0; i < s.x.size(); ++i)
      if (winding_number(table, Vec3(s.x[i], s.y[i], s.z[i])) > 0.5) ++inside;
    EXPECT_EQ(sim.stats().collider_penetrations, 0u) << "frame " << f;
  }
  EXPECT_EQ(inside, 0u);
  // It drapes: the cloth beyond the top's edges hangs 10 cm and more below it.
  const State& s = sim.state();
  for (std::size_t i = 0; i < s.x.size(); ++i)
    if (s.y[i] < 0.65) ++over_edge;
  EXPECT_GT(over_edge, s.x.size() / 20);
}

// Particles that end up behind the fast scene's board (it spans z 0.315..0.325).
std::size_t behind_board(const Simulation& sim) {
  std::size_t n = 0;
  const State& s = sim.state();
  for (std::size_t i = 0; i < s.x.size(); ++i)
    if (s.z[i] > 0.325 && std::abs(s.x[i]) < 1.0 && std::abs(s.y[i] - 0.5) < 1.0) ++n;
  return n;
}

TEST(Fast, NothingTunnelsThroughTheThinBoard) {
  for (const std::string& solver : solver_names()) {
    if (kSanitized && solver != "implicit-euler" && solver != "symplectic-euler") continue;
    std::vector<Override> o = {{"simulation.solver", solver}};
    // Stable steps for the explicit solvers; implicit Euler keeps the scene's 4 (4 cm a step).
    if (solver == "explicit-euler") o.push_back({"simulation.substeps", "1600"});
    if (solver == "symplectic-euler" || solver == "verlet")
      o.push_back({"simulation.substeps", "80"});
    if (solver == "xpbd") o.push_back({"simulation.substeps", "40"});
    Simulation sim(load_scene("fast", o));
    std::size_t worst = 0;
    for (int f = 0; f < 20; ++f) {
      sim.advance_frame();
      worst = std::max(worst, behind_board(sim));
    }
    EXPECT_EQ(worst, 0u) << solver;
    EXPECT_LT(centre_of_mass(sim).z(), 0.32) << solver;
  }
}

TEST(Fast, WithoutTheSweptTestTheSheetPassesThrough) {  // the check above can fail
  Simulation sim(load_scene("fast", {{"collision.continuous", "false"}}));
  for (int f = 0; f < 20; ++f) sim.advance_frame();
  EXPECT_GT(behind_board(sim), sim.model().particle_count / 2);
}

// A closed box mesh answers the same signed distance and normal as the analytic box.
TEST(MeshCollider, ClosedBoxMeshMatchesTheAnalyticBox) {
  const Vec3 half(0.3, 0.1, 0.2);
  std::vector<Vec3> v;
  for (int k = 0; k < 8; ++k)
    v.emplace_back(k & 1 ? half.x() : -half.x(), k & 2 ? half.y() : -half.y(),
                   k & 4 ? half.z() : -half.z());
  const std::vector<std::int32_t> t = {0, 4, 6, 0, 6, 2, 1, 3, 7, 1, 7, 5, 0, 1, 5, 0, 5, 4,
                                       2, 6, 7, 2, 7, 3, 0, 2, 3, 0, 3, 1, 4, 5, 7, 4, 7, 6};
  const detail::MeshShape mesh(v, t, "box");
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-0.6, 0.6);
  for (int k = 0; k < 2000; ++k) {
    const Vec3 p(u(rng), u(rng), u(rng));
    const detail::SurfaceQuery a = mesh.distance(p), b = detail::box_distance(half, p);
    ASSERT_NEAR(a.distance, b.distance, 1e-12) << p.transpose();
    if (std::abs(b.distance) > 1e-6) {
      ASSERT_GT(a.normal.dot(b.normal), 0.999) << p.transpose();
    }
  }
}

TEST(MeshCollider, OpenMeshIsRefusedWithTheEdge) {
  const std::vector<Vec3> v = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1)};
  try {
    detail::MeshShape mesh(v, {0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3, 1, 2, 3}, "tet.obj");
    (void)mesh;
    FAIL() << "an edge in three triangles was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("not closed"), std::string::npos) << e.what();
  }
  const std::vector<Vec3> open = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(1, 1, 0),
                                  Vec3(2, 0, 0)};
  EXPECT_THROW(detail::MeshShape(open, {0, 1, 2, 1, 3, 2, 1, 4, 3, 4, 3, 0}, "open.obj"), Error);
}

TEST(Shapes, CapsuleAndBoxDistances) {
  const detail::SurfaceQuery c =
      detail::capsule_distance(Vec3(0, 0, 0), Vec3(0, 1, 0), 0.1, Vec3(0.3, 0.5, 0));
  EXPECT_NEAR(c.distance, 0.2, 1e-14);
  EXPECT_NEAR(c.normal.x(), 1.0, 1e-14);
  const detail::SurfaceQuery cap =
      detail::capsule_distance(Vec3(0, 0, 0), Vec3(0, 1, 0), 0.1, Vec3(0, 1.5, 0));
  EXPECT_NEAR(cap.distance, 0.4, 1e-14);  // beyond the end cap
  const detail::SurfaceQuery corner = detail::box_distance(Vec3(1, 1, 1), Vec3(2, 2, 1));
  EXPECT_NEAR(corner.distance, std::sqrt(2.0), 1e-14);
  const detail::SurfaceQuery in = detail::box_distance(Vec3(1, 1, 1), Vec3(0.9, 0, 0));
  EXPECT_NEAR(in.distance, -0.1, 1e-14);
  EXPECT_NEAR(in.normal.x(), 1.0, 1e-14);
}

ColliderSettings moving_sphere() {
  ColliderSettings c;
  c.type = ColliderType::kSphere;
  c.center = Vec3(1.0, 0.0, 0.0);
  c.radius = 0.5;
  return c;
}

TEST(MovingCollider, SurfaceVelocityOfASpinningSphere) {
  ColliderSettings c = moving_sphere();
  c.motion.angular_velocity = Vec3(0.0, 2.0, 0.0);  // about its centre
  c.motion.start = 1.0;
  ColliderSet set({c}, "", "test");
  const Vec3 p = c.center + Vec3(0.0, 0.0, 0.5);  // on the surface, +z of the centre
  set.begin_step(0.5, 0.51);
  EXPECT_NEAR(set.query(0, p).velocity.norm(), 0.0, 1e-15);  // not spinning yet
  set.begin_step(2.0, 2.0 + 1e-6);
  const Vec3 v = set.query(0, p).velocity;  // omega x r = (0, 2, 0) x (0, 0, 0.5) = (1, 0, 0)
  EXPECT_NEAR(v.x(), 1.0, 1e-6);
  EXPECT_NEAR(v.z(), 0.0, 1e-5);
  EXPECT_NEAR(set.query(0, p).phi, -c.thickness, 1e-12);
}

TEST(MovingCollider, KeyframesInterpolateOffsetAndRotation) {
  ColliderSettings c;
  c.type = ColliderType::kBox;
  c.size = Vec3(2.0, 0.2, 0.2);
  c.thickness = 0.0;
  c.motion.keyframes = {{0.0, Vec3(0, 0, 0), Vec3(0, 0, 0)},
                        {1.0, Vec3(0, 1, 0), Vec3(0, 0, 90)},
                        {2.0, Vec3(0, 1, 0), Vec3(0, 0, 90)}};
  ColliderSet set({c}, "", "test");
  set.begin_step(0.5, 0.5);
  // At t = 0.5: lifted 0.5 m, turned 45 degrees about z: the bar's tip (1, 0, 0) is at
  // (cos 45, 0.5 + sin 45, 0).
  const Vec3 tip(std::sqrt(0.5), 0.5 + std::sqrt(0.5), 0.0);
  EXPECT_NEAR(set.query(0, tip).phi, 0.0, 1e-12);
  set.begin_step(5.0, 5.0);  // after the last key: held there
  EXPECT_NEAR(set.query(0, Vec3(0.0, 2.0, 0.0)).phi, 0.0, 1e-12);
}

TEST(MovingCollider, ASphereSweepingThroughCarriesTheClothAlong) {
  // A 10 cm sphere moving at 3 m/s through a hanging sheet's middle: with the swept test in
  // the sphere's frame, no particle is left inside it.
  Settings s;
  s.cloth.nu = s.cloth.nv = 21;
  s.cloth.width = s.cloth.height = 0.5;
  s.cloth.center = Vec3(0.0, 1.0, 0.0);
  s.cloth.v_axis = Vec3(0.0, -1.0, 0.0);
  s.pins.push_back({{"row:0"}});
  ColliderSettings c = moving_sphere();
  c.center = Vec3(0.0, 1.0, -0.3);
  c.radius = 0.1;
  c.motion.velocity = Vec3(0.0, 0.0, 3.0);
  s.colliders.push_back(c);
  s.simulation.substeps = 40;
  Simulation sim(s);
  std::size_t worst = 0;
  for (int f = 0; f < 12; ++f) {
    sim.advance_frame();
    worst = std::max(worst, sim.count_penetrations());
  }
  EXPECT_EQ(worst, 0u);
  EXPECT_GT(centre_of_mass(sim).z(), 0.02);  // pushed along
}

TEST(ColliderScene, BadCollidersAreRefused) {
  const auto error = [](const std::string& collider) {
    try {
      load_scene_text("[[collider]]\n" + collider, "bad.toml", "bad", "");
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(error("type = \"cone\"").find("bad.toml:2"), std::string::npos);
  EXPECT_NE(error("type = \"box\"").find("size"), std::string::npos);
  EXPECT_NE(error("type = \"box\"\nsize = [1, 0, 1]").find("> 0"), std::string::npos);
  EXPECT_NE(error("type = \"capsule\"\nfrom = [0,0,0]\nto = [0,1,0]").find("radius"),
            std::string::npos);
  EXPECT_NE(error("type = \"mesh\"").find("mesh"), std::string::npos);
  EXPECT_NE(error("type = \"mesh\"\nmesh = \"nope.obj\"").find("nope.obj"), std::string::npos);
  EXPECT_NE(error("type = \"plane\"\nfriction = 0.5\nstatic_friction = 0.3").find("at least"),
            std::string::npos);
  EXPECT_NE(error("type = \"plane\"\nradius = 1").find("unknown key"), std::string::npos);
  EXPECT_NE(error("type = \"sphere\"\nvelocity = [1,0,0]\n[[collider.keyframe]]\ntime = 0")
                .find("either"),
            std::string::npos);
  EXPECT_NE(error("type = \"sphere\"\n[[collider.keyframe]]\ntime = 1\n[[collider.keyframe]]\n"
                  "time = 0.5")
                .find("after the previous"),
            std::string::npos);
}

}  // namespace
}  // namespace drape::test
