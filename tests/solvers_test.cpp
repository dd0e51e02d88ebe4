// Large-step solvers against closed forms: backward Euler's damping, a hanging chain's
// elongation, stiff sheets at 60 Hz.
#include "helpers.h"

#include <gtest/gtest.h>
#include <cmath>

namespace drape::test {
namespace {

// Backward Euler on x'' = -w^2 x multiplies the energy (1/2)(v^2 + w^2 x^2) by exactly
// 1 / (1 + w^2 h^2) per step (its amplification matrix is (I - h J)^-1 with J skew in the
// energy norm), so the amplitude falls by (1 + w^2 h^2)^(-n/2) after n steps. Both backward
// Euler solvers: implicit Euler with CG to 1e-14; the projective solver, whose fixed matrix
// m + h^2 k is the exact Hessian along the spring, so one iteration solves the step.
TEST(BackwardEuler, UndampedOscillatorDecaysByTheClosedFormFactor) {
  const double m = 0.1, k = 10.0, h = 0.01, amplitude = 0.01;  // w h = 0.1
  for (const auto& [solver, tolerance] :
       {std::pair{"implicit-euler", 1e-9}, {"projective", 1e-6}}) {
    Model model = particles_model({Vec3(0, 0, 0), Vec3(1.0 + amplitude, 0, 0)}, m);
    add_test_spring(model, 0, 1, 1.0, k);
    SolverOptions options;
    options.cg_tolerance = 1e-14;
    Integration it(std::move(model), solver, h, Vec3::Zero(), options);
    it.state.inv_mass[0] = 0.0;
    auto energy = [&] {
      const double x = it.state.x[1] - 1.0;
      return 0.5 * m * it.state.vx[1] * it.state.vx[1] + 0.5 * k * x * x;
    };
    const double e0 = energy();
    const int n = 200;
    for (int i = 0; i < n; ++i) it.step();
    const double factor = std::pow(1.0 + (k / m) * h * h, -n);
    EXPECT_NEAR(energy() / e0, factor, tolerance * factor) << solver;
    EXPECT_NEAR(std::sqrt(energy() / e0), std::pow(1.0 + (k / m) * h * h, -0.5 * n), tolerance)
        << solver;
    EXPECT_LT(factor, 0.2) << solver;  // the damping is strong enough to be a real check
  }
}

// 20 masses of 0.01 kg below a fixed point, springs of 0.05 m and 100 N/m: spring j from the
// bottom carries j masses, so the chain lengthens by m g N (N + 1) / (2 k) in all. Damping
// c = 2 N*s/m gives the slowest mode a damping ratio c w1 / 2k = 0.08, so it settles in 20 s.
constexpr int kLinks = 20;
constexpr double kLinkMass = 0.01, kLinkRest = 0.05, kLinkK = 100.0, kG = 9.81;

// `rest_speed`: the fastest a particle may still move at the end (m/s).
double chain_elongation(const std::string& solver, double dt, int steps,
                        const SolverOptions& options = {}, double rest_speed = 1e-4) {
  std::vector<Vec3> points;
  for (int i = 0; i <= kLinks; ++i) points.emplace_back(0.0, -kLinkRest * i, 0.0);
  Model model = particles_model(points, kLinkMass);
  for (int i = 0; i < kLinks; ++i) add_test_spring(model, i, i + 1, kLinkRest, kLinkK, 2.0);
  Integration it(std::move(model), solver, dt, Vec3(0, -kG, 0), options);
  it.state.inv_mass[0] = 0.0;
  for (int i = 0; i < steps; ++i) it.step();
  double speed = 0.0;
  for (double v : it.state.vy) speed = std::max(speed, std::abs(v));
  EXPECT_LT(speed, rest_speed) << solver << ": not at rest";
  return -it.state.y[kLinks] - kLinkRest * kLinks;
}

TEST(Chain, ImplicitEulerElongationWithinOnePercent) {
  const double expected = kLinkMass * kG * kLinks * (kLinks + 1) / (2.0 * kLinkK);
  EXPECT_NEAR(chain_elongation("implicit-euler", 1.0 / 60.0, 60 * 20), expected, 0.01 * expected);
}

// The projective solver converges to the same backward Euler step at one step a frame.
TEST(Chain, ProjectiveElongationWithinOnePercent) {
  const double expected = kLinkMass * kG * kLinks * (kLinks + 1) / (2.0 * kLinkK);
  EXPECT_NEAR(chain_elongation("projective", 1.0 / 60.0, 60 * 20), expected, 0.01 * expected);
}

// In double precision the chain comes to rest; in float (the default) it stops at the float
// sweeps' noise floor: a position is known to an ulp of the chain's 1.2 m length (1.2e-7 m),
// and v = dx / h turns that into about 6e-4 m/s at h = 1/4800 s. The elongation is the same.
TEST(Chain, XpbdElongationWithinTwoPercentAtDefaultSettings) {
  SimulationSettings defaults;  // 60 fps, 1 iteration, at the scenes' 80 substeps
  defaults.substeps = 80;
  const double expected = kLinkMass * kG * kLinks * (kLinks + 1) / (2.0 * kLinkK);
  const int steps = defaults.fps * defaults.substeps * 20;
  SolverOptions reference;
  reference.double_precision = true;
  EXPECT_NEAR(chain_elongation("xpbd", defaults.dt(), steps, reference), expected, 0.02 * expected);
  const double floor = 2.0 * std::ldexp(1.2, -23) / defaults.dt();  // two ulps a step
  EXPECT_NEAR(chain_elongation("xpbd", defaults.dt(), steps, {}, floor), expected, 0.02 * expected);
}

// A stiff sheet (5000 N/m, 0.2 kg/m^2, 70 x 70) held along its top edge, at 60 frames per
// second for 5 s.
Settings stiff_sheet(const std::string& solver, int substeps, int iterations = 1) {
  const char* grid = kSanitized ? "[35, 35]" : "[70, 70]";  // smaller under the sanitizers
  return load_scene("hanging", {{"cloth.grid", grid},
                                {"material.stretch", "5000"},
                                {"pin.0.select", "edge:top"},
                                {"cloth.v_axis", "[0, -1, 0]"},
                                {"material.drag", "0.3"},
                                {"simulation.solver", solver},
                                {"simulation.substeps", std::to_string(substeps)},
                                {"simulation.iterations", std::to_string(iterations)},
                                {"simulation.cg_tolerance", "1e-4"}});
}

void expect_stable_and_taut(const Settings& s) {
  Simulation sim(s);
  ASSERT_EQ(sim.model().particle_count, std::size_t(s.cloth.nu * s.cloth.nv));
  for (int f = 0; f < s.simulation.frame_count(); ++f) sim.advance_frame();  // throws on blow-up
  EXPECT_LT(sim.stats().max_strain, 0.02) << s.simulation.solver;
  EXPECT_LT(sim.stats().kinetic, 1e-6) << s.simulation.solver;
}

TEST(StiffSheet, ImplicitEulerOneStepPerFrame) {
  expect_stable_and_taut(stiff_sheet("implicit-euler", 1));
}

TEST(StiffSheet, XpbdTwentySubsteps) {
  // One iteration per substep leaves each spring stretched by an extra F h^2 (w_a + w_b)
  // (3.7 % at the top row here); four bring it under 2 % (1.3 %).
  expect_stable_and_taut(stiff_sheet("xpbd", 20, 4));
}

TEST(StiffSheet, SymplecticEulerAtATenthOfTheFrameIsCaughtBlowingUp) {
  Simulation sim(stiff_sheet("symplectic-euler", 10));
  try {
    for (int f = 0; f < 300; ++f) sim.advance_frame();
    FAIL() << "symplectic Euler survived dt = 1/600 on a 5000 N/m sheet";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kBlowUp);
    EXPECT_NE(std::string(e.what()).find("blew up at frame"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("simulation.substeps=20"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace drape::test

namespace drape::test {
namespace {

TEST(Xpbd, ZeroComplianceChainIsInextensible) {
  // stretch = inf in a scene gives alpha = 1/k = 0: the chain keeps its length (up to the
  // h^2 g of one step's drift per link), where k = 100 N/m stretched it 0.206 m.
  std::vector<Vec3> points;
  for (int i = 0; i <= kLinks; ++i) points.emplace_back(0.0, -kLinkRest * i, 0.0);
  Model model = particles_model(points, kLinkMass);
  for (int i = 0; i < kLinks; ++i) add_test_spring(model, i, i + 1, kLinkRest, INFINITY, 2.0);
  const double h = 1.0 / (60.0 * 80.0);  // s, 80 substeps at 60 fps
  SolverOptions options;
  options.iterations = 4;
  Integration it(std::move(model), "xpbd", h, Vec3(0, -kG, 0), options);
  it.state.inv_mass[0] = 0.0;
  for (int i = 0; i < 4800 * 3; ++i) it.step();
  EXPECT_LT(-it.state.y[kLinks] - kLinkRest * kLinks, 1e-3);
  EXPECT_GT(-it.state.y[kLinks] - kLinkRest * kLinks, -1e-9);
}

TEST(Xpbd, InfiniteStiffnessNeedsXpbdAndReportsConstraintForces) {
  try {
    (void)load_scene("hanging", {{"material.stretch", "inf"}});
    FAIL() << "an inextensible sheet loaded for symplectic Euler";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("needs simulation.solver = \"xpbd\""), std::string::npos)
        << e.what();
  }
  // With xpbd, the pins' reaction (from the constraint multipliers) balances the weight at rest.
  Simulation sim(load_scene("hanging", {{"material.stretch", "inf"},
                                        {"simulation.solver", "xpbd"},
                                        {"simulation.substeps", "20"},
                                        {"simulation.iterations", "2"},
                                        {"cloth.grid", "[15, 15]"},
                                        {"material.drag", "1.2"}}));
  for (int f = 0; f < 240; ++f) sim.advance_frame();
  const double weight = sim.model().total_mass * kG;
  EXPECT_NEAR(sim.pin_reaction().y(), weight, 0.01 * weight);
  EXPECT_TRUE(std::isfinite(sim.stats().total));
}

// XPBD's constraint forces drive the threshold rule (its springs have no force of their own).
TEST(Xpbd, TearsUnderItsConstraintForces) {
  Simulation sim(load_scene_text(
      "[simulation]\nduration = 3.0\nsolver = \"xpbd\"\nsubsteps = 20\n"
      "[cloth]\ngrid = [35, 35]\ncenter = [0.0, 1.5, 0.0]\nv_axis = [0.0, -1.0, 0.0]\n"
      "[material]\ndrag = 0.1\n[[pin]]\nselect = \"edge:top\"\n"
      "[[motion]]\nselect = \"edge:bottom\"\ndirection = [0.0, -1.0, 0.0]\nspeed = 0.25\n"
      "start = 0.2\nend = 2.0\n[tearing]\nmax_force = 1.0\n",
      "xpbd-tear.toml", "xpbd-tear", ""));
  for (int f = 0; f < sim.settings().simulation.frame_count(); ++f) sim.advance_frame();
  EXPECT_GT(sim.stats().broken_springs, 100u);
}

}  // namespace
}  // namespace drape::test
