// A collider's shape in its own frame, and the table of shapes. Each shape is one file
// (plane.cpp, sphere.cpp, capsule.cpp, box.cpp, mesh.cpp) that defines its signed distance, its
// bound, where its frame sits in the scene and a triangle mesh of its surface; the table in
// shapes.cpp names each shape's file by a line. Adding a shape adds one file and one line there
// (plus its keys in the scene loader, scene/scene_colliders.cpp).
#pragma once

#include <drape/settings.h>

#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace drape::detail {

// Signed distance from a point to a shape's surface (< 0 inside) and the outward unit normal at
// the closest surface point, in the shape's own frame.
struct SurfaceQuery {
  double distance;
  Vec3 normal;
};

// A rigid transform x -> R x + t.
struct Pose {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Vec3 t = Vec3::Zero();
  Vec3 apply(const Vec3& p) const { return R * p + t; }
  Vec3 inverse(const Vec3& p) const { return R.transpose() * (p - t); }
  Pose then(const Pose& outer) const { return {outer.R * R, outer.R * t + outer.t}; }
};

// Rotation of `degrees` about x, then y, then z.
Eigen::Matrix3d rotation_xyz(const Vec3& degrees);

// A shape's surface as triangles in the shape's frame, for pictures and caches (the colliders
// a picture or a cache shows; collider_meshes.cpp poses them).
struct SurfaceMesh {
  std::vector<float> positions;         // 3 per vertex
  std::vector<float> normals;           // 3 per vertex, unit
  std::vector<std::int32_t> triangles;  // 3 per triangle, counter-clockwise seen from outside
};

class MeshShape;

class Shape {
 public:
  virtual ~Shape() = default;
  // Signed distance to the surface, p in the shape's frame.
  virtual SurfaceQuery distance(const Vec3& p) const = 0;
  // Shape frame -> where the scene puts it at t = 0.
  virtual Pose placement() const = 0;
  // The point a motion turns about when the scene names none (scene coordinates).
  virtual Vec3 pivot() const = 0;
  // A sphere in the shape's frame that holds the whole shape (radius inf: unbounded).
  virtual Vec3 bound_centre() const { return Vec3::Zero(); }
  virtual double bound_radius() const = 0;
  // The surface as triangles (nothing for an unbounded shape: a plane is drawn as a ground).
  virtual void tessellate(SurfaceMesh& out) const = 0;
  // The triangle mesh behind the shape, or null (queries costly enough to cache clearance).
  virtual const MeshShape* mesh() const { return nullptr; }
};

// Where a shape finds the files a scene names (mesh colliders).
struct ShapeSource {
  const std::string& base_dir;  // the scene's folder, "" for a built-in scene
  const std::string& source;    // the scene, for messages
};

// One line of the table of shapes.
struct ShapeEntry {
  ColliderType type;
  const char* name;  // "sphere": reactions.csv's columns, messages
  // Throws Error(kInput) for a shape that cannot be made (a mesh that cannot be read).
  std::unique_ptr<Shape> (*make)(const ColliderSettings& settings, const ShapeSource& from);
};

// The entry of a collider type.
const ShapeEntry& shape_entry(ColliderType type);

// Tessellation helpers shared by the shapes (shapes.cpp).
void push_vertex(SurfaceMesh& m, const Vec3& p, const Vec3& n);
// A sphere of radius r about c, latitude-longitude.
void tessellate_sphere(SurfaceMesh& m, const Vec3& c, double r, int slices, int stacks);

}  // namespace drape::detail
