// The dihedral angle of a hinge and its gradient, shared by the bake (rest angles), the force
// pass, the implicit solver's Jacobian and the XPBD bending constraint.
#pragma once

#include <drape/settings.h>

#include <cmath>

namespace drape::detail {

// Hinge x0-x1 with wings x2 (triangle x0 x1 x2) and x3 (triangle x1 x0 x3). With the area
// vectors N1 = (x2 - x0) x (x2 - x1), N2 = (x3 - x1) x (x3 - x0) and e = x1 - x0,
//   theta = atan2((N2 x N1) . e/|e|, N1 . N2),   0 when flat, > 0 when folded towards N1,
// and (Bridson, Marino & Fedkiw 2003, "Simulation of clothing with folds and wrinkles", sec. 4)
//   d theta/d x2 = |e| N1/|N1|^2,   d theta/d x3 = |e| N2/|N2|^2,
//   d theta/d x0 = ((x2 - x1).e/|e|) N1/|N1|^2 + ((x3 - x1).e/|e|) N2/|N2|^2,
//   d theta/d x1 = -((x2 - x0).e/|e|) N1/|N1|^2 - ((x3 - x0).e/|e|) N2/|N2|^2.
// The four gradients sum to zero (translation invariance); tests/bending_test.cpp checks
// them against finite differences. Returns false for a degenerate hinge (zero-area triangle).
inline bool dihedral(const Vec3& x0, const Vec3& x1, const Vec3& x2, const Vec3& x3, double& theta,
                     Vec3 grad[4]) {
  const Vec3 e = x1 - x0;
  const Vec3 n1 = (x2 - x0).cross(x2 - x1), n2 = (x3 - x1).cross(x3 - x0);
  const double len = e.norm(), a1 = n1.squaredNorm(), a2 = n2.squaredNorm();
  if (!(len > 1e-12) || !(a1 > 1e-30) || !(a2 > 1e-30)) return false;
  const Vec3 u = e / len;
  theta = std::atan2(n2.cross(n1).dot(u), n1.dot(n2));
  const Vec3 g1 = n1 / a1, g2 = n2 / a2;
  grad[0] = (x2 - x1).dot(u) * g1 + (x3 - x1).dot(u) * g2;
  grad[1] = -(x2 - x0).dot(u) * g1 - (x3 - x0).dot(u) * g2;
  grad[2] = len * g1;
  grad[3] = len * g2;
  return true;
}

}  // namespace drape::detail
