// Integrators against closed forms: oscillator period, free fall, energy behaviour.
#include "helpers.h"

#include <gtest/gtest.h>
#include <cmath>
#include <numbers>

namespace drape::test {
namespace {

constexpr double kMass = 0.1, kStiffness = 10.0;  // omega = 10 rad/s, T = 0.628 s

// Particle 0 fixed at the origin, particle 1 on a spring of rest length 1 along x, pulled
// `amplitude` out. No gravity, no damping.
Integration oscillator(const std::string& solver, double dt, double amplitude = 0.01) {
  Model m = particles_model({Vec3(0, 0, 0), Vec3(1.0 + amplitude, 0, 0)}, kMass);
  add_test_spring(m, 0, 1, 1.0, kStiffness);
  Integration it(std::move(m), solver, dt, Vec3::Zero());
  it.state.inv_mass[0] = 0.0;
  return it;
}

double oscillator_energy(const Integration& it) {
  const double stretch = it.state.x[1] - it.state.x[0] - 1.0;
  return 0.5 * kMass * it.state.vx[1] * it.state.vx[1] + 0.5 * kStiffness * stretch * stretch;
}

// Mean period from upward zero crossings of the displacement, interpolated linearly.
double measured_period(const std::string& solver, double dt, int periods) {
  Integration it = oscillator(solver, dt);
  std::vector<double> crossings;
  double previous = it.state.x[1] - 1.0;
  for (int n = 1; crossings.size() < std::size_t(periods) + 1; ++n) {
    it.step();
    const double now = it.state.x[1] - 1.0;
    if (previous < 0.0 && now >= 0.0)
      crossings.push_back(dt * (n - 1 + previous / (previous - now)));
    previous = now;
    if (n > 10000000) break;
  }
  return (crossings.back() - crossings.front()) / periods;
}

TEST(Oscillator, SymplecticEulerPeriodWithinOnePercent) {
  const double expected = 2.0 * std::numbers::pi * std::sqrt(kMass / kStiffness);
  const double period = measured_period("symplectic-euler", 1e-3, 20);
  EXPECT_NEAR(period, expected, 0.01 * expected);
  // At omega h = 0.01 the discrete period is within (omega h)^2 / 24 of the exact one.
  EXPECT_NEAR(period, expected, 1e-4 * expected);
}

TEST(Oscillator, VerletPeriodWithinOnePercent) {
  const double expected = 2.0 * std::numbers::pi * std::sqrt(kMass / kStiffness);
  EXPECT_NEAR(measured_period("verlet", 1e-3, 20), expected, 0.01 * expected);
}

TEST(Oscillator, SpringForceIsHookeAlongTheSpring) {
  Model m = particles_model({Vec3(0, 0, 0), Vec3(0.3, 0.4, 0)}, kMass);  // length 0.5
  add_test_spring(m, 0, 1, 0.4, 20.0, 0.0);
  Integration it(std::move(m), "symplectic-euler", 1e-3, Vec3::Zero());
  compute_forces(it.model, it.state, it.ctx);
  // F_1 = -k (|x1 - x0| - l) u = -20 * 0.1 * (0.6, 0.8)
  EXPECT_NEAR(it.ctx.fx[1], -1.2, 1e-12);
  EXPECT_NEAR(it.ctx.fy[1], -1.6, 1e-12);
  EXPECT_NEAR(it.ctx.fx[0], 1.2, 1e-12);
  EXPECT_NEAR(it.ctx.fy[0], 1.6, 1e-12);
}

TEST(Oscillator, DampingActsAlongTheSpringOnly) {
  Model m = particles_model({Vec3(0, 0, 0), Vec3(1, 0, 0)}, kMass);
  add_test_spring(m, 0, 1, 1.0, 0.0, 2.0);
  Integration it(std::move(m), "symplectic-euler", 1e-3, Vec3::Zero());
  it.state.vx[1] = 0.5;  // separating along the spring
  it.state.vy[1] = 3.0;  // across it: no damping
  compute_forces(it.model, it.state, it.ctx);
  EXPECT_NEAR(it.ctx.fx[1], -1.0, 1e-12);
  EXPECT_EQ(it.ctx.fy[1], 0.0);
}

// Closed forms after n steps from rest, with g along -y:
//   symplectic Euler y_n = y0 - g h^2 n (n + 1) / 2, explicit Euler y_n = y0 - g h^2 n (n - 1) / 2,
//   velocity Verlet y_n = y0 - g (n h)^2 / 2 (exact for constant acceleration).
TEST(FreeFall, EachIntegratorMatchesItsClosedForm) {
  const double g = 9.81, h = 1e-3;
  const int n = 1000;
  struct Case {
    const char* solver;
    double drop;
  } cases[] = {{"symplectic-euler", g * h * h * n * (n + 1) / 2.0},
               {"explicit-euler", g * h * h * n * (n - 1) / 2.0},
               {"verlet", g * (n * h) * (n * h) / 2.0}};
  for (const Case& c : cases) {
    Integration it(particles_model({Vec3(0, 10, 0)}, 0.01), c.solver, h, Vec3(0, -g, 0));
    for (int i = 0; i < n; ++i) it.step();
    EXPECT_NEAR(10.0 - it.state.y[0], c.drop, 1e-10) << c.solver;
    EXPECT_NEAR(-it.state.vy[0], g * n * h, 1e-10) << c.solver;
    // Against the exact fall 1/2 g t^2, the Euler methods are off by g h t / 2.
    EXPECT_NEAR(std::abs(10.0 - it.state.y[0] - 0.5 * g * (n * h) * (n * h)),
                c.solver == std::string("verlet") ? 0.0 : 0.5 * g * h * (n * h), 1e-10)
        << c.solver;
  }
}

// Largest relative deviation of the oscillator's energy from its start over 1e5 steps.
double worst_energy_drift(const std::string& solver) {
  Integration it = oscillator(solver, 1e-3);
  const double e0 = oscillator_energy(it);
  double worst = 0.0;
  for (int i = 0; i < 100000; ++i) {
    it.step();
    worst = std::max(worst, std::abs(oscillator_energy(it) / e0 - 1.0));
  }
  return worst;
}

TEST(Energy, SymplecticEulerStaysBoundedOver1e5Steps) {
  // Symplectic Euler conserves a modified energy: the true one oscillates by about omega h / 2.
  const double worst = worst_energy_drift("symplectic-euler");
  EXPECT_LT(worst, 0.01);
  EXPECT_GT(worst, 1e-4);  // it does oscillate: this is not an exact integrator
}

TEST(Energy, ExplicitEulerGrowsOver1e5Steps) {
  // A small amplitude, so that the grown oscillation (x148) stays linear (never folds the spring).
  Integration it = oscillator("explicit-euler", 1e-3, 1e-4);
  const double e0 = oscillator_energy(it);
  for (int i = 0; i < 100000; ++i) it.step();
  // Each step multiplies the energy by 1 + (omega h)^2 = 1.0001: e^10 after 1e5 steps.
  EXPECT_NEAR(oscillator_energy(it) / e0, std::pow(1.0001, 100000),
              0.01 * std::pow(1.0001, 100000));
}

TEST(Energy, VerletStaysBoundedOver1e5Steps) {
  EXPECT_LT(worst_energy_drift("verlet"), 1e-3);
}

}  // namespace
}  // namespace drape::test
