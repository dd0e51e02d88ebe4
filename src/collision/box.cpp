// A box centred at the origin of its frame, axis-aligned there, with half extents e. With
// q = |p| - e (per axis): outside, d = |max(q, 0)|; inside, d = max(qx, qy, qz) (the nearest
// face). The normal points from the closest surface point to p (outside) or out of the nearest
// face (inside).
#include "collision/collider.h"

#include <algorithm>

namespace drape::detail {

SurfaceQuery box_distance(const Vec3& half, const Vec3& p) {
  const Vec3 q = p.cwiseAbs() - half;
  const Vec3 sign(p.x() < 0.0 ? -1.0 : 1.0, p.y() < 0.0 ? -1.0 : 1.0, p.z() < 0.0 ? -1.0 : 1.0);
  if (q.maxCoeff() > 0.0) {
    const Vec3 out = q.cwiseMax(0.0);
    const double d = out.norm();
    return {d, out.cwiseProduct(sign) / d};
  }
  int axis = 0;
  const double d = q.maxCoeff(&axis);
  Vec3 n = Vec3::Zero();
  n[axis] = sign[axis];
  return {d, n};
}

}  // namespace drape::detail
