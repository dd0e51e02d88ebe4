// A capsule: the points within `radius` of the segment a-b. d = |p - q| - r, q the closest
// point of the segment. Its frame is the scene's: a and b are where the scene writes them.
#include "collision/collider.h"

#include <algorithm>
#include <numbers>

namespace drape::detail {

SurfaceQuery capsule_distance(const Vec3& a, const Vec3& b, double radius, const Vec3& p) {
  const Vec3 ab = b - a;
  const double len2 = ab.squaredNorm();
  const double s = len2 > 0.0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  const Vec3 r = p - (a + s * ab);
  const double d = r.norm();
  if (d < 1e-12) {  // on the axis: out along any direction perpendicular to it
    const Vec3 side = ab.unitOrthogonal();
    return {-radius, len2 > 0.0 ? side : Vec3::UnitY()};
  }
  return {d - radius, r / d};
}

namespace {

// The cylinder part of a capsule from a to b (the caps are spheres).
void tessellate_cylinder(SurfaceMesh& m, const Vec3& a, const Vec3& b, double r, int slices) {
  const Vec3 axis = b - a;
  if (axis.norm() == 0.0) return;
  const Vec3 n0 = axis.normalized();
  const Vec3 u = (std::abs(n0.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY()).cross(n0).normalized();
  const Vec3 v = n0.cross(u);
  const auto first = std::int32_t(m.positions.size() / 3);
  for (int i = 0; i <= slices; ++i) {
    const double phi = 2.0 * std::numbers::pi * i / slices;
    const Vec3 n = std::cos(phi) * u + std::sin(phi) * v;
    for (const Vec3& end : {a, b}) push_vertex(m, end + r * n, n);
  }
  for (int i = 0; i < slices; ++i) {
    const std::int32_t k = first + 2 * i;
    m.triangles.insert(m.triangles.end(), {k, k + 2, k + 1, k + 1, k + 2, k + 3});
  }
}

class Capsule final : public Shape {
 public:
  explicit Capsule(const ColliderSettings& c) : from_(c.from), to_(c.to), radius_(c.radius) {}
  SurfaceQuery distance(const Vec3& p) const override {
    return capsule_distance(from_, to_, radius_, p);
  }
  Pose placement() const override { return {}; }
  Vec3 pivot() const override { return 0.5 * (from_ + to_); }
  Vec3 bound_centre() const override { return 0.5 * (from_ + to_); }
  double bound_radius() const override { return 0.5 * (to_ - from_).norm() + radius_; }
  void tessellate(SurfaceMesh& m) const override {
    tessellate_sphere(m, from_, radius_, 48, 24);
    tessellate_sphere(m, to_, radius_, 48, 24);
    tessellate_cylinder(m, from_, to_, radius_, 48);
  }

 private:
  Vec3 from_, to_;
  double radius_;
};

}  // namespace

std::unique_ptr<Shape> make_capsule(const ColliderSettings& c, const ShapeSource&) {
  return std::make_unique<Capsule>(c);
}

}  // namespace drape::detail
