// The table of collider shapes: one line each, naming the file that defines the shape.
#include "collision/shape.h"

#include <drape/error.h>

#include <numbers>

namespace drape::detail {

// Each in its own file.
std::unique_ptr<Shape> make_plane(const ColliderSettings& c, const ShapeSource& from);
std::unique_ptr<Shape> make_sphere(const ColliderSettings& c, const ShapeSource& from);
std::unique_ptr<Shape> make_capsule(const ColliderSettings& c, const ShapeSource& from);
std::unique_ptr<Shape> make_box(const ColliderSettings& c, const ShapeSource& from);
std::unique_ptr<Shape> make_mesh(const ColliderSettings& c, const ShapeSource& from);

namespace {

const ShapeEntry kShapes[] = {
    {ColliderType::kPlane, "plane", make_plane},        // plane.cpp
    {ColliderType::kSphere, "sphere", make_sphere},     // sphere.cpp
    {ColliderType::kCapsule, "capsule", make_capsule},  // capsule.cpp
    {ColliderType::kBox, "box", make_box},              // box.cpp
    {ColliderType::kMesh, "mesh", make_mesh},           // mesh.cpp
};

}  // namespace

const ShapeEntry& shape_entry(ColliderType type) {
  for (const ShapeEntry& e : kShapes)
    if (e.type == type) return e;
  throw Error(ErrorKind::kInput, "a collider of a type with no shape");
}

Eigen::Matrix3d rotation_xyz(const Vec3& degrees) {
  const Vec3 r = degrees * (M_PI / 180.0);
  return (Eigen::AngleAxisd(r.z(), Vec3::UnitZ()) * Eigen::AngleAxisd(r.y(), Vec3::UnitY()) *
          Eigen::AngleAxisd(r.x(), Vec3::UnitX()))
      .toRotationMatrix();
}

void push_vertex(SurfaceMesh& m, const Vec3& p, const Vec3& n) {
  m.positions.insert(m.positions.end(), {float(p.x()), float(p.y()), float(p.z())});
  m.normals.insert(m.normals.end(), {float(n.x()), float(n.y()), float(n.z())});
}

void tessellate_sphere(SurfaceMesh& m, const Vec3& c, double r, int slices, int stacks) {
  const auto first = std::int32_t(m.positions.size() / 3);
  for (int j = 0; j <= stacks; ++j) {
    const double theta = std::numbers::pi * j / stacks;
    for (int i = 0; i <= slices; ++i) {
      const double phi = 2.0 * std::numbers::pi * i / slices;
      const Vec3 n(std::sin(theta) * std::cos(phi), std::cos(theta),
                   std::sin(theta) * std::sin(phi));
      push_vertex(m, c + r * n, n);
    }
  }
  for (int j = 0; j < stacks; ++j)
    for (int i = 0; i < slices; ++i) {
      const std::int32_t a = first + j * (slices + 1) + i, b = a + slices + 1;
      m.triangles.insert(m.triangles.end(), {a, a + 1, b, a + 1, b + 1, b});
    }
}

}  // namespace drape::detail
