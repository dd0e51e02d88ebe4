// Bending: the dihedral hinge and the angle spring against finite differences, the grid's
// bending energy in every direction, and every solver against the clamped-beam deflection.
#include "helpers.h"
#include "model/angle_spring.h"
#include "model/dihedral.h"

#include <gtest/gtest.h>
#include <cmath>
#include <random>

namespace drape::test {
namespace {

std::array<Vec3, 4> random_points(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::array<Vec3, 4> x;
  for (Vec3& p : x) p = Vec3(u(rng), u(rng), u(rng));
  return x;
}

TEST(Dihedral, GradientMatchesFiniteDifferences) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 20; ++trial) {
    std::array<Vec3, 4> x = random_points(rng);
    double theta = 0.0;
    Vec3 g[4];
    ASSERT_TRUE(detail::dihedral(x[0], x[1], x[2], x[3], theta, g));
    EXPECT_LT((g[0] + g[1] + g[2] + g[3]).norm(), 1e-12);  // translation invariance
    for (int v = 0; v < 4; ++v)
      for (int c = 0; c < 3; ++c) {
        constexpr double kStep = 1e-6;
        std::array<Vec3, 4> p = x, m = x;
        p[v][c] += kStep;
        m[v][c] -= kStep;
        double tp = 0.0, tm = 0.0;
        Vec3 unused[4];
        detail::dihedral(p[0], p[1], p[2], p[3], tp, unused);
        detail::dihedral(m[0], m[1], m[2], m[3], tm, unused);
        EXPECT_NEAR((tp - tm) / (2 * kStep), g[v][c], 1e-6 * (1.0 + std::abs(g[v][c])));
      }
  }
  // Flat is 0, and folding the second wing towards the first triangle's normal is positive.
  double flat = 1.0, folded = 0.0;
  Vec3 g[4];
  detail::dihedral({0, 0, 0}, {1, 0, 0}, {0.5, 1, 0}, {0.5, -1, 0}, flat, g);
  detail::dihedral({0, 0, 0}, {1, 0, 0}, {0.5, 1, 0}, {0.5, -1, 0.3}, folded, g);
  EXPECT_EQ(flat, 0.0);
  EXPECT_GT(std::abs(folded), 0.2);
}

// compute_forces on a model of one element must give f = -dE/dx, E its energy.
TEST(Bending, ElementForcesAreMinusTheEnergyGradient) {
  std::mt19937 rng(11);
  for (int kind = 0; kind < 2; ++kind) {
    const std::array<Vec3, 4> x = random_points(rng);
    Model m = particles_model({x[0], x[1], x[2], x[3]}, 0.01);
    if (kind == 0) {
      m.hinges.a = {0}, m.hinges.b = {1}, m.hinges.c = {2}, m.hinges.d = {3};
      m.hinges.rest_angle = {0.3};
      m.hinges.stiffness = {2.0};
    } else {
      m.angles.a = {0}, m.angles.b = {1}, m.angles.c = {2};
      m.angles.stiffness = {3.0};
    }
    auto energy = [&m](const std::array<Vec3, 4>& p) {
      double theta = 0.0;
      Vec3 g[4], r;
      Eigen::Matrix3d p1, p2;
      if (!m.hinges.a.empty()) {
        detail::dihedral(p[0], p[1], p[2], p[3], theta, g);
        return 0.5 * 2.0 * (theta - 0.3) * (theta - 0.3);
      }
      detail::angle_spring(p[0], p[1], p[2], r, p1, p2);
      return 0.5 * 3.0 * r.squaredNorm();
    };
    State s = State::from_model(m);
    StepContext ctx;
    ctx.in.gravity = Vec3::Zero();
    ctx.in.threads = 1;
    ctx.allocate(m);
    compute_forces(m, s, ctx);
    for (int v = 0; v < 4; ++v)
      for (int c = 0; c < 3; ++c) {
        constexpr double kStep = 1e-6;
        std::array<Vec3, 4> p = x, q = x;
        p[v][c] += kStep;
        q[v][c] -= kStep;
        const double f = c == 0 ? ctx.fx[v] : c == 1 ? ctx.fy[v] : ctx.fz[v];
        EXPECT_NEAR(f, -(energy(p) - energy(q)) / (2 * kStep), 1e-6 * (1.0 + std::abs(f)))
            << (kind == 0 ? "hinge" : "angle spring") << " vertex " << v << " axis " << c;
      }
  }
}

// A grid rolled onto a cylinder of curvature kappa stores 1/2 B kappa^2 per unit area whatever
// the direction of the roll (rows, columns, diagonals): no mesh-direction bias.
TEST(Bending, GridEnergyOfACylinderIsTheSameInEveryDirection) {
  constexpr double kB = 2e-5, kKappa = 4.0, kSize = 0.2;
  Simulation sim(load_scene_text(
      fmt::format("[cloth]\ngrid = [41, 41]\nsize = [{0}, {0}]\ncenter = [0, 0, 0]\n"
                  "[material]\nbend = {1}\nstretch = 0\nshear = 0\n",
                  kSize, kB),
      "cylinder.toml", "cylinder", ""));
  const Model& m = sim.model();
  const double inner = kSize * (1.0 - 1.0 / 40.0);  // a row has no element at its two ends
  for (double degrees : {0.0, 22.5, 45.0, 67.5, 90.0, 135.0}) {
    const double phi = degrees * M_PI / 180.0, radius = 1.0 / kKappa;
    const Vec3 along(std::cos(phi), 0, std::sin(phi)), axis(-std::sin(phi), 0, std::cos(phi));
    State& s = sim.mutable_state();
    for (std::size_t i = 0; i < m.particle_count; ++i) {
      const Vec3 p(m.rest_x[i], m.rest_y[i], m.rest_z[i]);
      const double arc = p.dot(along);
      const Vec3 q = p.dot(axis) * axis + radius * std::sin(arc / radius) * along +
                     Vec3(0, radius * (1.0 - std::cos(arc / radius)), 0);
      s.x[i] = q.x(), s.y[i] = q.y(), s.z[i] = q.z();
    }
    const double expected = 0.5 * kB * kKappa * kKappa * kSize * inner;
    EXPECT_NEAR(sim.stats().elastic / expected, 1.0, 0.03) << degrees << " degrees";
  }
}

// A strip clamped on one side and bent by its own weight, Gamma = W g L^3 / B = 0.5: the beam
// solution drops the tip by 0.0623 L (elastica; 1/8 Gamma = 0.0625 linearised). Every solver
// that reaches a rest state must agree (explicit Euler gains energy and never settles).
TEST(Bending, EverySolverHoldsTheCantileverDeflection) {
  CantileverSetup setup;
  setup.segments = 10;
  const MaterialSettings m = material_library().front();  // default: B 1e-5 N*m, 0.2 kg/m^2
  const double length = std::cbrt(0.5 * m.bend_warp / (m.density * 9.81));
  for (const std::string& solver : solver_names()) {
    if (solver == "explicit-euler") continue;
    setup.overrides = {{"simulation.solver", fmt::format("\"{}\"", solver)},
                       {"material.stretch", "50"},
                       {"material.shear", "5"}};
    if (solver != "implicit-euler") setup.overrides.push_back({"simulation.substeps", "400"});
    const Settings scene =
        load_scene_text(cantilever_scene(setup, length), "strip", "strip", "", setup.overrides);
    const CantileverShape shape = cantilever_shape(scene, length);
    EXPECT_NEAR(shape.tip_drop / length, 0.0623, 0.02 * 0.0623) << solver;
  }
}

}  // namespace
}  // namespace drape::test
