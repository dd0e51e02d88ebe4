// An infinite plane through the origin of its frame with outward unit normal n: d = p . n. The
// frame sits at the scene's `point`; pictures and caches draw it as a ground.
#include "collision/collider.h"

#include <limits>

namespace drape::detail {

SurfaceQuery plane_distance(const Vec3& normal, const Vec3& p) {
  return {p.dot(normal), normal};
}

namespace {

class Plane final : public Shape {
 public:
  explicit Plane(const ColliderSettings& c) : point_(c.point), normal_(c.normal) {}
  SurfaceQuery distance(const Vec3& p) const override { return plane_distance(normal_, p); }
  Pose placement() const override { return {Eigen::Matrix3d::Identity(), point_}; }
  Vec3 pivot() const override { return point_; }
  double bound_radius() const override { return std::numeric_limits<double>::infinity(); }
  void tessellate(SurfaceMesh&) const override {}

 private:
  Vec3 point_, normal_;
};

}  // namespace

std::unique_ptr<Shape> make_plane(const ColliderSettings& c, const ShapeSource&) {
  return std::make_unique<Plane>(c);
}

}  // namespace drape::detail
