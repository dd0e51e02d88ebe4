// The colliders of a run's caches: each solid as its shape tessellates it
// (collider_meshes.h), each plane as a square ground.
#include <drape/cache.h>

#include <fmt/format.h>
#include <algorithm>
#include <cmath>
#include <limits>

namespace drape {

namespace {

// A square of side 2 * half centred under `point`, in the plane of `normal`, facing it.
CacheMesh ground(const Vec3& point, const Vec3& normal, double half, const std::string& name) {
  const Vec3 n = normal.normalized();
  const Vec3 any = std::abs(n.x()) < 0.9 ? Vec3(1, 0, 0) : Vec3(0, 1, 0);
  const Vec3 a = n.cross(any).normalized() * half, b = n.cross(a).normalized() * half;
  CacheMesh m;
  m.name = name;
  const Vec3 corners[4] = {point - a - b, point + a - b, point + a + b, point - a + b};
  for (const Vec3& c : corners)
    m.positions.insert(m.positions.end(), {float(c.x()), float(c.y()), float(c.z())});
  // Counter-clockwise seen from the side the normal points to: (a x b) . n > 0 for this order.
  const bool ccw = a.cross(b).dot(n) > 0.0;
  m.triangles = ccw ? std::vector<std::int32_t>{0, 1, 2, 0, 2, 3}
                    : std::vector<std::int32_t>{0, 2, 1, 0, 3, 2};
  return m;
}

}  // namespace

double ground_half_size(const std::vector<Vec3>& positions) {
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::max()), hi = -lo;
  for (const Vec3& p : positions) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  return positions.empty() ? 1.0 : std::max(0.5, (hi - lo).maxCoeff());
}

CacheColliders::CacheColliders(const Settings& settings, double ground_half_size)
    : meshes_(settings), half_size_(ground_half_size) {}

const std::vector<CacheMesh>& CacheColliders::at(double t) {
  meshes_.pose(t, solids_, planes_);
  out_.resize(solids_.size() + planes_.size());
  for (std::size_t i = 0; i < solids_.size(); ++i) {
    out_[i].name = fmt::format("collider_{}", i);
    out_[i].positions = solids_[i].positions;
    out_[i].triangles = solids_[i].triangles;
  }
  for (std::size_t i = 0; i < planes_.size(); ++i)
    out_[solids_.size() + i] =
        ground(planes_[i].point, planes_[i].normal, half_size_, fmt::format("ground_{}", i));
  return out_;
}

}  // namespace drape
