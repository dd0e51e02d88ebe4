// A capsule: the points within `radius` of the segment a-b. d = |p - q| - r, q the closest
// point of the segment.
#include "collision/collider.h"

#include <algorithm>

namespace drape::detail {

SurfaceQuery capsule_distance(const Vec3& a, const Vec3& b, double radius, const Vec3& p) {
  const Vec3 ab = b - a;
  const double len2 = ab.squaredNorm();
  const double s = len2 > 0.0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  const Vec3 r = p - (a + s * ab);
  const double d = r.norm();
  if (d < 1e-12) {  // on the axis: out along any direction perpendicular to it
    const Vec3 side = ab.unitOrthogonal();
    return {-radius, len2 > 0.0 ? side : Vec3::UnitY()};
  }
  return {d - radius, r / d};
}

}  // namespace drape::detail
