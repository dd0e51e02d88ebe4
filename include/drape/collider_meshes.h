// A scene's colliders as triangle meshes posed at a time, for whatever shows them: pictures
// (render.h) and animation caches (cache.h). The shapes are tessellated once, in their own
// frames; the meshes are read once.
#pragma once

#include <drape/settings.h>

#include <cstdint>
#include <memory>
#include <vector>

namespace drape {

// A collider's surface in world coordinates (m), posed at a time.
struct ColliderMesh {
  std::vector<float> positions;         // 3 per vertex
  std::vector<float> normals;           // 3 per vertex, unit (flat on a box's or a mesh's faces)
  std::vector<std::int32_t> triangles;  // 3 per triangle, counter-clockwise seen from outside
};

// A plane collider at a time: drawn as a ground, not tessellated.
struct ColliderPlane {
  Vec3 point, normal;  // m; unit
};

class ColliderMeshes {
 public:
  // Throws Error(kInput) for a collider mesh that cannot be read, as the simulation would.
  explicit ColliderMeshes(const Settings& settings);
  ~ColliderMeshes();
  ColliderMeshes(const ColliderMeshes&) = delete;
  ColliderMeshes& operator=(const ColliderMeshes&) = delete;
  // The colliders at time t (s), in scene order: every plane into `planes`, every other shape
  // into `solids` (both cleared first).
  void pose(double t, std::vector<ColliderMesh>& solids, std::vector<ColliderPlane>& planes) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace drape
