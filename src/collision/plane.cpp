// An infinite plane through `point` with outward `normal`: signed distance (x - p) . n.
#include "collision/collider.h"

namespace drape::detail {

ContactQuery plane_query(const ColliderSettings& c, double x, double y, double z) {
  const double phi = (x - c.point.x()) * c.normal.x() + (y - c.point.y()) * c.normal.y() +
                     (z - c.point.z()) * c.normal.z() - c.thickness;
  return {phi, c.normal.x(), c.normal.y(), c.normal.z()};
}

void collide_plane(const ColliderSettings& c, State& s, int threads) {
  const double nx = c.normal.x(), ny = c.normal.y(), nz = c.normal.z();
  const double offset = c.point.dot(c.normal) + c.thickness;
  const std::ptrdiff_t n = std::ptrdiff_t(s.x.size());
#pragma omp parallel for schedule(static) num_threads(threads) if (s.x.size() > kCollideGrain)
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    if (s.inv_mass[i] == 0.0) continue;
    const double phi = s.x[i] * nx + s.y[i] * ny + s.z[i] * nz - offset;
    if (phi < 0.0) respond(s, i, phi, nx, ny, nz, c.friction, c.restitution);
  }
}

std::size_t count_inside_plane(const ColliderSettings& c, const State& s) {
  const double offset = c.point.dot(c.normal);
  std::size_t count = 0;
  for (std::size_t i = 0; i < s.x.size(); ++i)
    if (s.inv_mass[i] != 0.0 &&
        s.x[i] * c.normal.x() + s.y[i] * c.normal.y() + s.z[i] * c.normal.z() - offset < -1e-9)
      ++count;
  return count;
}

}  // namespace drape::detail
