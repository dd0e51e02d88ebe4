// A solid sphere centred at the origin of its frame: d = |p| - r, normal p / |p|. The frame sits
// at the scene's `center`.
#include "collision/collider.h"

namespace drape::detail {

SurfaceQuery sphere_distance(double radius, const Vec3& p) {
  const double d = p.norm();
  if (d < 1e-12) return {-radius, Vec3::UnitY()};  // at the very centre: out upwards
  return {d - radius, p / d};
}

namespace {

class Sphere final : public Shape {
 public:
  explicit Sphere(const ColliderSettings& c) : center_(c.center), radius_(c.radius) {}
  SurfaceQuery distance(const Vec3& p) const override { return sphere_distance(radius_, p); }
  Pose placement() const override { return {Eigen::Matrix3d::Identity(), center_}; }
  Vec3 pivot() const override { return center_; }
  double bound_radius() const override { return radius_; }
  void tessellate(SurfaceMesh& m) const override {
    tessellate_sphere(m, Vec3::Zero(), radius_, 64, 32);
  }

 private:
  Vec3 center_;
  double radius_;
};

}  // namespace

std::unique_ptr<Shape> make_sphere(const ColliderSettings& c, const ShapeSource&) {
  return std::make_unique<Sphere>(c);
}

}  // namespace drape::detail
