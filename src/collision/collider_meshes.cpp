// The colliders' surfaces for pictures and caches: each shape's own tessellation (shape.h),
// posed with the collider's motion.
#include <drape/collider_meshes.h>

#include "collision/collider.h"

namespace drape {

struct ColliderMeshes::Impl {
  detail::ColliderSet set;
  std::vector<detail::SurfaceMesh> local;  // each collider's surface in its own frame

  explicit Impl(const Settings& s) : set(s.colliders, s.base_dir, s.source) {
    for (std::size_t i = 0; i < set.size(); ++i) set[i].shape().tessellate(local.emplace_back());
  }
};

ColliderMeshes::ColliderMeshes(const Settings& settings)
    : impl_(std::make_unique<Impl>(settings)) {}
ColliderMeshes::~ColliderMeshes() = default;

void ColliderMeshes::pose(double t, std::vector<ColliderMesh>& solids,
                          std::vector<ColliderPlane>& planes) const {
  solids.clear();
  planes.clear();
  for (std::size_t i = 0; i < impl_->set.size(); ++i) {
    const detail::Collider& collider = impl_->set[i];
    const detail::Pose pose = collider.pose_at(t);
    if (collider.settings().type == ColliderType::kPlane) {
      planes.push_back({pose.t, (pose.R * collider.settings().normal).normalized()});
      continue;
    }
    const detail::SurfaceMesh& m = impl_->local[i];
    ColliderMesh& out = solids.emplace_back();
    out.positions.resize(m.positions.size());
    out.normals.resize(m.normals.size());
    out.triangles = m.triangles;
    for (std::size_t k = 0; k + 2 < m.positions.size(); k += 3) {
      const Vec3 p = pose.apply(Vec3(m.positions[k], m.positions[k + 1], m.positions[k + 2]));
      const Vec3 n = pose.R * Vec3(m.normals[k], m.normals[k + 1], m.normals[k + 2]);
      for (std::size_t j = 0; j < 3; ++j) {
        out.positions[k + j] = float(p[int(j)]);
        out.normals[k + j] = float(n[int(j)]);
      }
    }
  }
}

}  // namespace drape
