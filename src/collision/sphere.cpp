// A solid sphere centred at the origin of its frame: d = |p| - r, normal p / |p|.
#include "collision/collider.h"

namespace drape::detail {

SurfaceQuery sphere_distance(double radius, const Vec3& p) {
  const double d = p.norm();
  if (d < 1e-12) return {-radius, Vec3::UnitY()};  // at the very centre: out upwards
  return {d - radius, p / d};
}

}  // namespace drape::detail
