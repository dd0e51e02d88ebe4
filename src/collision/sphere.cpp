// A solid sphere: signed distance |x - c| - r, outward normal (x - c) / |x - c|.
#include "collision/collider.h"

namespace drape::detail {

ContactQuery sphere_query(const ColliderSettings& c, double x, double y, double z) {
  const double dx = x - c.center.x(), dy = y - c.center.y(), dz = z - c.center.z();
  const double d = std::sqrt(dx * dx + dy * dy + dz * dz);
  if (d < 1e-12) return {-(c.radius + c.thickness), 0.0, 1.0, 0.0};
  return {d - c.radius - c.thickness, dx / d, dy / d, dz / d};
}

void collide_sphere(const ColliderSettings& c, State& s, int threads) {
  const double reach = c.radius + c.thickness;
  const std::ptrdiff_t n = std::ptrdiff_t(s.x.size());
#pragma omp parallel for schedule(static) num_threads(threads) if (s.x.size() > kCollideGrain)
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    if (s.inv_mass[i] == 0.0) continue;
    const double dx = s.x[i] - c.center.x(), dy = s.y[i] - c.center.y(), dz = s.z[i] - c.center.z();
    const double d2 = dx * dx + dy * dy + dz * dz;
    if (d2 >= reach * reach) continue;
    const double d = std::sqrt(d2);
    if (d < 1e-12) {  // at the very centre: push out upwards
      respond(s, i, -reach, 0.0, 1.0, 0.0, c.friction, c.restitution);
      continue;
    }
    respond(s, i, d - reach, dx / d, dy / d, dz / d, c.friction, c.restitution);
  }
}

std::size_t count_inside_sphere(const ColliderSettings& c, const State& s) {
  std::size_t count = 0;
  const double r = c.radius - 1e-9;
  for (std::size_t i = 0; i < s.x.size(); ++i) {
    const double dx = s.x[i] - c.center.x(), dy = s.y[i] - c.center.y(), dz = s.z[i] - c.center.z();
    if (s.inv_mass[i] != 0.0 && dx * dx + dy * dy + dz * dz < r * r) ++count;
  }
  return count;
}

}  // namespace drape::detail
