// The angle spring of three consecutive particles a-b-c (model.h: AngleSprings), shared by the
// implicit solver's Jacobian, the XPBD bending constraint and the elastic energy of the stats.
// The force pass (forces.cpp) writes the same formula out without the 3x3 projectors.
#pragma once

#include <drape/settings.h>

#include <Eigen/Core>

namespace drape::detail {

// r = t2 - t1 with t1 = (x_b - x_a)/l1, t2 = (x_c - x_b)/l2, and the projectors
// P1 = (I - t1 t1^T)/l1, P2 = (I - t2 t2^T)/l2 that give its Jacobian:
//   dr/dx_a = P1,   dr/dx_b = -(P1 + P2),   dr/dx_c = P2.
// The energy 1/2 k |r|^2 then gives f_a = -k P1 r, f_b = k (P1 + P2) r, f_c = -k P2 r.
// |r| = 2 sin(phi/2) for a turning angle phi, so the energy is 1/2 k phi^2 to within 1% up to
// phi = 20 degrees (bending over one grid cell; a resolved sheet stays far below). Unlike the
// angle itself, r is smooth at phi = 0, the flat rest state. Returns false for a zero-length
// segment.
inline bool angle_spring(const Vec3& xa, const Vec3& xb, const Vec3& xc, Vec3& r,
                         Eigen::Matrix3d& p1, Eigen::Matrix3d& p2) {
  const Vec3 d1 = xb - xa, d2 = xc - xb;
  const double l1 = d1.norm(), l2 = d2.norm();
  if (!(l1 > 1e-12) || !(l2 > 1e-12)) return false;
  const Vec3 t1 = d1 / l1, t2 = d2 / l2;
  r = t2 - t1;
  p1 = (Eigen::Matrix3d::Identity() - t1 * t1.transpose()) / l1;
  p2 = (Eigen::Matrix3d::Identity() - t2 * t2.transpose()) / l2;
  return true;
}

}  // namespace drape::detail
