#include "collision/collider.h"

namespace drape::detail {

namespace {

// The list of collider shapes.
void collide_one(const ColliderSettings& c, State& s, int threads) {
  switch (c.type) {
    case ColliderType::kPlane:
      collide_plane(c, s, threads);
      break;
    case ColliderType::kSphere:
      collide_sphere(c, s, threads);
      break;
  }
}

std::size_t count_one(const ColliderSettings& c, const State& s) {
  switch (c.type) {
    case ColliderType::kPlane:
      return count_inside_plane(c, s);
    case ColliderType::kSphere:
      return count_inside_sphere(c, s);
  }
  return 0;
}

}  // namespace

ContactQuery collider_query(const ColliderSettings& c, double x, double y, double z) {
  switch (c.type) {
    case ColliderType::kPlane:
      return plane_query(c, x, y, z);
    case ColliderType::kSphere:
      return sphere_query(c, x, y, z);
  }
  return {1e300, 0.0, 1.0, 0.0};
}

void collide_all(const std::vector<ColliderSettings>& colliders, State& s, int threads) {
  // Where two colliders meet (a sphere resting on the ground) pushing out of one can push into
  // the other; a second pass settles such particles. Each pass is a projection, so it converges.
  const int passes = colliders.size() > 1 ? 2 : 1;
  for (int pass = 0; pass < passes; ++pass)
    for (const ColliderSettings& c : colliders) collide_one(c, s, threads);
}

std::size_t count_penetrations(const std::vector<ColliderSettings>& colliders, const State& s) {
  std::size_t total = 0;
  for (const ColliderSettings& c : colliders) total += count_one(c, s);
  return total;
}

}  // namespace drape::detail
