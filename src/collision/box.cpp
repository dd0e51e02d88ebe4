// A box centred at the origin of its frame, axis-aligned there, with half extents e. With
// q = |p| - e (per axis): outside, d = |max(q, 0)|; inside, d = max(qx, qy, qz) (the nearest
// face). The normal points from the closest surface point to p (outside) or out of the nearest
// face (inside). The frame sits at the scene's `center`, turned by its `rotation`.
#include "collision/collider.h"

#include <algorithm>

namespace drape::detail {

SurfaceQuery box_distance(const Vec3& half, const Vec3& p) {
  const Vec3 q = p.cwiseAbs() - half;
  const Vec3 sign(p.x() < 0.0 ? -1.0 : 1.0, p.y() < 0.0 ? -1.0 : 1.0, p.z() < 0.0 ? -1.0 : 1.0);
  if (q.maxCoeff() > 0.0) {
    const Vec3 out = q.cwiseMax(0.0);
    const double d = out.norm();
    return {d, out.cwiseProduct(sign) / d};
  }
  int axis = 0;
  const double d = q.maxCoeff(&axis);
  Vec3 n = Vec3::Zero();
  n[axis] = sign[axis];
  return {d, n};
}

namespace {

class Box final : public Shape {
 public:
  explicit Box(const ColliderSettings& c)
      : pose_{rotation_xyz(c.rotation), c.center}, size_(c.size) {}
  SurfaceQuery distance(const Vec3& p) const override { return box_distance(0.5 * size_, p); }
  Pose placement() const override { return pose_; }
  Vec3 pivot() const override { return pose_.t; }
  double bound_radius() const override { return 0.5 * size_.norm(); }
  // One flat-shaded quad per face, counter-clockwise seen from outside.
  void tessellate(SurfaceMesh& m) const override {
    const Vec3 h = 0.5 * size_;
    for (int axis = 0; axis < 3; ++axis)
      for (int sign : {-1, 1}) {
        Vec3 n = Vec3::Zero();
        n[axis] = sign;
        const int a1 = (axis + 1) % 3, a2 = (axis + 2) % 3;
        const auto first = std::int32_t(m.positions.size() / 3);
        for (int k = 0; k < 4; ++k) {
          Vec3 p = Vec3::Zero();
          p[axis] = sign * h[axis];
          p[a1] = ((k == 1 || k == 2) ? 1 : -1) * h[a1];
          p[a2] = (k >= 2 ? 1 : -1) * h[a2];
          push_vertex(m, p, n);
        }
        if (sign > 0)
          m.triangles.insert(m.triangles.end(),
                             {first, first + 1, first + 2, first, first + 2, first + 3});
        else
          m.triangles.insert(m.triangles.end(),
                             {first, first + 2, first + 1, first, first + 3, first + 2});
      }
  }

 private:
  Pose pose_;
  Vec3 size_;
};

}  // namespace

std::unique_ptr<Shape> make_box(const ColliderSettings& c, const ShapeSource&) {
  return std::make_unique<Box>(c);
}

}  // namespace drape::detail
