// The force Jacobians handed to the implicit solver, against central finite differences.
#include "solvers/spring_jacobian.h"

#include <gtest/gtest.h>
#include <Eigen/Eigenvalues>
#include <random>

namespace drape::test {
namespace {

// Central differences of f_a with respect to x_a (or v_a): d f_a / d (.)_a, column by column.
template <class F>
Mat3 finite_difference(F force, const Vec3& at, double step) {
  Mat3 j;
  for (int c = 0; c < 3; ++c) {
    Vec3 plus = at, minus = at;
    plus[c] += step;
    minus[c] -= step;
    j.col(c) = (force(plus) - force(minus)) / (2.0 * step);
  }
  return j;
}

double relative_error(const Mat3& a, const Mat3& b) {
  return (a - b).norm() / std::max(1e-300, b.norm());
}

struct Configuration {
  Vec3 xa, xb, va, vb;
  double rest, k, c;
};

// Random springs, half stretched (rest < length) and half compressed (rest > length).
std::vector<Configuration> configurations() {
  std::mt19937_64 rng(20261213);
  std::uniform_real_distribution<double> coord(-1.0, 1.0), ratio(0.3, 0.9), gain(1.0, 1e4);
  std::vector<Configuration> out;
  for (int i = 0; i < 200; ++i) {
    Configuration c;
    c.xa = Vec3(coord(rng), coord(rng), coord(rng));
    c.xb = Vec3(coord(rng), coord(rng), coord(rng));
    c.va = Vec3(coord(rng), coord(rng), coord(rng));
    c.vb = Vec3(coord(rng), coord(rng), coord(rng));
    const double length = (c.xa - c.xb).norm();
    c.rest = i % 2 == 0 ? length * ratio(rng) : length / ratio(rng);
    c.k = gain(rng);
    c.c = gain(rng) * 1e-3;
    out.push_back(c);
  }
  return out;
}

TEST(Jacobian, ElasticForceMatchesFiniteDifferencesStretchedAndCompressed) {
  int stretched = 0, compressed = 0;
  for (const Configuration& c : configurations()) {
    const double length = (c.xa - c.xb).norm();
    (length > c.rest ? stretched : compressed)++;
    const Mat3 exact = -spring_stiffness_block(c.xa, c.xb, c.rest, c.k, false);  // df_a/dx_a
    const Mat3 fd_a =
        finite_difference([&](const Vec3& x) { return spring_elastic_force(x, c.xb, c.rest, c.k); },
                          c.xa, 1e-6 * length);
    EXPECT_LT(relative_error(exact, fd_a), 1e-5);
    // df_a/dx_b = -df_a/dx_a, and f_b = -f_a (so df_b/dx_b = df_a/dx_a).
    const Mat3 fd_b =
        finite_difference([&](const Vec3& x) { return spring_elastic_force(c.xa, x, c.rest, c.k); },
                          c.xb, 1e-6 * length);
    EXPECT_LT(relative_error(-exact, fd_b), 1e-5);
  }
  EXPECT_EQ(stretched, 100);
  EXPECT_EQ(compressed, 100);
}

TEST(Jacobian, DampingForceMatchesFiniteDifferences) {
  for (const Configuration& c : configurations()) {
    const Mat3 exact = -spring_damping_block(c.xa, c.xb, c.c);  // df_a/dv_a
    const Mat3 fd = finite_difference(
        [&](const Vec3& v) { return spring_damping_force(c.xa, c.xb, v, c.vb, c.c); }, c.va, 1e-4);
    EXPECT_LT(relative_error(exact, fd), 1e-5);
    const Mat3 fd_b = finite_difference(
        [&](const Vec3& v) { return spring_damping_force(c.xa, c.xb, c.va, v, c.c); }, c.vb, 1e-4);
    EXPECT_LT(relative_error(-exact, fd_b), 1e-5);
  }
}

TEST(Jacobian, DefiniteFormIsPositiveSemidefiniteAndExactWhenStretched) {
  for (const Configuration& c : configurations()) {
    const Mat3 definite = spring_stiffness_block(c.xa, c.xb, c.rest, c.k, true);
    const Mat3 exact = spring_stiffness_block(c.xa, c.xb, c.rest, c.k, false);
    const Eigen::SelfAdjointEigenSolver<Mat3> eig(definite);
    EXPECT_GE(eig.eigenvalues().minCoeff(), -1e-9 * c.k);
    if ((c.xa - c.xb).norm() > c.rest) {
      EXPECT_LT(relative_error(definite, exact), 1e-14);
    } else {
      // Compressed: the exact block is indefinite, which is why it is clamped.
      EXPECT_LT(Eigen::SelfAdjointEigenSolver<Mat3>(exact).eigenvalues().minCoeff(), 0.0);
    }
  }
}

}  // namespace
}  // namespace drape::test
