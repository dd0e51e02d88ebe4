// One spring's force and its analytic Jacobians, for the implicit solver (Baraff & Witkin 1998,
// section 4.1; tests/jacobian_test.cpp checks them against finite differences). For a spring
// from a to b with d = x_a - x_b, L = |d|, u = d / L:
//   elastic  f_a = -k (L - l) u              df_a/dx_a = -k [u u^T + (1 - l/L)(I - u u^T)]
//   damping  f_a = -c ((v_a - v_b) . u) u    df_a/dv_a = -c u u^T
// and f_b = -f_a, df_a/dx_b = -df_a/dx_a. Under compression (L < l) the transverse term
// (1 - l/L) is negative and the matrix indefinite; the "definite" form clamps it at 0
// (Choi & Ko 2002), which keeps the implicit system positive definite.
#pragma once

#include <drape/settings.h>

#include <Eigen/Core>
#include <algorithm>

namespace drape {

using Mat3 = Eigen::Matrix3d;

inline Vec3 spring_elastic_force(const Vec3& xa, const Vec3& xb, double rest, double k) {
  const Vec3 d = xa - xb;
  const double len = d.norm();
  return len > 1e-12 ? Vec3(-k * (len - rest) / len * d) : Vec3::Zero();
}

inline Vec3 spring_damping_force(const Vec3& xa, const Vec3& xb, const Vec3& va, const Vec3& vb,
                                 double c) {
  const Vec3 d = xa - xb;
  const double len = d.norm();
  if (len <= 1e-12) return Vec3::Zero();
  const Vec3 u = d / len;
  return -c * (va - vb).dot(u) * u;
}

// -df_a/dx_a: the spring's stiffness block, exact or clamped positive semi-definite.
inline Mat3 spring_stiffness_block(const Vec3& xa, const Vec3& xb, double rest, double k,
                                   bool definite) {
  const Vec3 d = xa - xb;
  const double len = d.norm();
  if (len <= 1e-12) return Mat3::Zero();
  const Vec3 u = d / len;
  double transverse = 1.0 - rest / len;
  if (definite) transverse = std::max(0.0, transverse);
  const Mat3 uu = u * u.transpose();
  return k * (uu + transverse * (Mat3::Identity() - uu));
}

// -df_a/dv_a: the damping block c u u^T.
inline Mat3 spring_damping_block(const Vec3& xa, const Vec3& xb, double c) {
  const Vec3 d = xa - xb;
  const double len = d.norm();
  if (len <= 1e-12) return Mat3::Zero();
  const Vec3 u = d / len;
  return c * u * u.transpose();
}

}  // namespace drape
