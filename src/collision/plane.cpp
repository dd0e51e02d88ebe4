// An infinite plane through the origin of its frame with outward unit normal n: d = p . n.
#include "collision/collider.h"

namespace drape::detail {

SurfaceQuery plane_distance(const Vec3& normal, const Vec3& p) {
  return {p.dot(normal), normal};
}

}  // namespace drape::detail
