// The projective solver (solvers/projective.cpp): its factor against the matrix it stands for,
// backward Euler's closed forms, and the peer scene's landing at one step a frame.
#include "helpers.h"
#include "solvers/projective_factor.h"

#include <gtest/gtest.h>
#include <cmath>
#include <random>

namespace drape::test {
namespace {

// A x for the system as the factor reads it: held rows the identity, couplings into held
// rows dropped from both sides.
std::vector<double> multiply(const detail::LaplacianSystem& s, const std::vector<double>& x) {
  const std::size_t n = s.diagonal.size();
  std::vector<double> y(3 * n, 0.0);
  std::vector<double> diagonal = s.diagonal;
  for (std::size_t e = 0; e < s.a.size(); ++e) {
    const std::size_t a = std::size_t(s.a[e]), b = std::size_t(s.b[e]);
    if (!s.fixed[a]) diagonal[a] += s.weight[e];
    if (!s.fixed[b]) diagonal[b] += s.weight[e];
    if (s.fixed[a] || s.fixed[b]) continue;
    for (std::size_t c = 0; c < 3; ++c) {
      y[3 * a + c] -= s.weight[e] * x[3 * b + c];
      y[3 * b + c] -= s.weight[e] * x[3 * a + c];
    }
  }
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t c = 0; c < 3; ++c)
      y[3 * i + c] += (s.fixed[i] ? 1.0 : diagonal[i]) * x[3 * i + c];
  return y;
}

TEST(ProjectiveFactor, SolvesTheGridLaplacianItFactored) {
  constexpr int kSide = 12;
  detail::LaplacianSystem s;
  std::mt19937 random(7);
  std::uniform_real_distribution<double> weight(1.0, 100.0), value(-1.0, 1.0);
  const std::size_t n = kSide * kSide;
  s.diagonal.assign(n, 1e-3);
  s.fixed.assign(n, 0);
  s.fixed[0] = s.fixed[kSide - 1] = 1;
  for (int j = 0; j < kSide; ++j)
    for (int i = 0; i < kSide; ++i) {
      const int p = j * kSide + i;
      for (const int q : {i + 1 < kSide ? p + 1 : -1, j + 1 < kSide ? p + kSide : -1,
                          i + 1 < kSide && j + 1 < kSide ? p + kSide + 1 : -1}) {
        if (q < 0) continue;
        s.a.push_back(p);
        s.b.push_back(q);
        s.weight.push_back(weight(random));
      }
    }
  detail::SparseFactor factor;
  ASSERT_TRUE(factor.factor(s));
  EXPECT_GT(factor.nonzeros(), s.a.size());  // fill-in below the diagonal
  std::vector<double> b(3 * n), work(3 * n);
  for (double& v : b) v = value(random);
  std::vector<double> x = b;
  factor.solve(x.data(), work.data());
  const std::vector<double> ax = multiply(s, x);
  double error = 0.0, size = 0.0;
  for (std::size_t k = 0; k < 3 * n; ++k) {
    error = std::max(error, std::abs(ax[k] - b[k]));
    size = std::max(size, std::abs(b[k]));
  }
  EXPECT_LT(error, 1e-4 * size);  // L is stored in float
  EXPECT_GT(error, 0.0);          // ... and the measure sees it
}

// Backward Euler under gravity alone: v_n = n h g and y_n = h^2 g n (n + 1) / 2.
TEST(Projective, FreeFallIsBackwardEuler) {
  Model model = particles_model({Vec3(0, 0, 0)}, 0.1);
  const double h = 1.0 / 60.0, g = 9.81;
  Integration it(std::move(model), "projective", h, Vec3(0, -g, 0));
  const int n = 30;
  for (int i = 0; i < n; ++i) it.step();
  EXPECT_NEAR(it.state.vy[0], -n * h * g, 1e-12);
  EXPECT_NEAR(it.state.y[0], -h * h * g * n * (n + 1) / 2.0, 1e-12);
}

// The peer scene at one step a frame through the landing on the sphere: no blow-up, the strain
// within 3 %, nothing inside (implicit Euler blows up here at 128^2).
TEST(Projective, PeerSceneLandsAtOneStepAFrame) {
  const int n = kSanitized ? 24 : 48;
  Simulation sim(load_scene("peer", {{"simulation.solver", "projective"},
                                     {"simulation.substeps", "1"},
                                     {"material.stretch", "20000"},
                                     {"cloth.grid", fmt::format("[{}, {}]", n, n)}}));
  double worst = 0.0;
  for (int f = 0; f < 90; ++f) {
    sim.advance_frame();
    if (f >= 30) worst = std::max(worst, sim.stats().max_strain);  // after the landing
  }
  EXPECT_LT(worst, 0.03);
  EXPECT_EQ(sim.stats().collider_penetrations, 0u);
}

}  // namespace
}  // namespace drape::test
