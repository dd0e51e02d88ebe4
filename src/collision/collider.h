// Colliders: each shape is a file (plane.cpp, sphere.cpp, capsule.cpp, box.cpp, mesh.cpp) and a
// line in the table of shapes (shape.h, shapes.cpp); collide.cpp holds the rigid motion of each
// collider over time, the swept (continuous) test and the contact response they all share.
#pragma once

#include <drape/settings.h>
#include <drape/state.h>

#include "collision/shape.h"

#include <Eigen/Geometry>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <vector>

namespace drape::detail {

inline constexpr std::size_t kCollideGrain = 2048;  // fewer particles: one thread

// The shapes' queries; p in the shape's frame.
SurfaceQuery plane_distance(const Vec3& normal, const Vec3& p);  // plane through the origin
SurfaceQuery sphere_distance(double radius, const Vec3& p);      // centred at the origin
SurfaceQuery capsule_distance(const Vec3& a, const Vec3& b, double radius, const Vec3& p);
SurfaceQuery box_distance(const Vec3& half, const Vec3& p);  // centred, axis-aligned

// The part of a triangle abc that a closest point lies on: its face, a vertex or an edge.
enum class TriangleFeature : std::uint8_t {
  kFace,
  kVertexA,
  kVertexB,
  kVertexC,
  kEdgeAB,
  kEdgeBC,
  kEdgeCA,
};

// A closed triangle mesh with a bounding-volume hierarchy for closest-point queries; the sign
// comes from angle-weighted pseudo-normals (Baerentzen & Aanaes 2005), exact for a closed mesh.
class MeshShape {
 public:
  // Throws Error(kInput), naming `who`, for an open or degenerate mesh.
  MeshShape(std::vector<Vec3> vertices, std::vector<std::int32_t> triangles,
            const std::string& who);
  SurfaceQuery distance(const Vec3& p) const;
  const std::vector<Vec3>& vertices() const { return vertices_; }
  const std::vector<std::int32_t>& triangles() const { return triangles_; }

 private:
  struct Node {
    Eigen::Vector3d lo = Eigen::Vector3d::Zero(), hi = Eigen::Vector3d::Zero();
    std::int32_t first = 0,
                 count = 0;  // leaf: triangles order_[first, first + count); else count = 0
    std::int32_t right = 0;  // inner node: the right child (the left one follows it)
  };
  std::int32_t build(std::int32_t first, std::int32_t count);
  const Vec3& pseudo_normal(std::size_t t, TriangleFeature feature) const;
  std::vector<Vec3> vertices_;
  std::vector<std::int32_t> triangles_;
  std::vector<Vec3> face_normal_, edge_normal_, vertex_normal_;  // edge_normal_: 3 per face
  std::vector<std::int32_t> order_;
  std::vector<Vec3> centroid_;
  std::vector<Node> nodes_;
};

// Closest point on triangle abc to p: the point, and the feature it lies on. Ericson,
// "Real-Time Collision Detection" 5.1.5.
Vec3 closest_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c,
                         TriangleFeature& feature);
// The same, with the point's barycentric weights on a, b and c.
Vec3 closest_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c,
                         TriangleFeature& feature, Vec3& weights);

// A collider at run time: its shape, where the scene put it, and how it moves.
class Collider {
 public:
  Collider(const ColliderSettings& settings, const std::string& base_dir,
           const std::string& source);
  const ColliderSettings& settings() const { return settings_; }
  const Shape& shape() const { return *shape_; }
  // Signed distance to the shape's surface in its own frame.
  SurfaceQuery local(const Vec3& p) const { return shape_->distance(p); }
  // Where the shape is at time t: shape frame -> world.
  Pose pose_at(double t) const;
  bool moves() const { return settings_.motion.moves(); }
  bool cached() const { return mesh() != nullptr; }  // queries costly enough to cache clearance
  const MeshShape* mesh() const { return shape_->mesh(); }  // the mesh shape, or null
  // A sphere in the shape's frame that holds the whole shape (radius inf for a plane).
  const Vec3& bound_centre() const { return bound_centre_; }
  double bound_radius() const { return bound_radius_; }

 private:
  ColliderSettings settings_;
  std::shared_ptr<const Shape> shape_;
  Pose base_;  // shape frame -> the scene's placement at t = 0
  Vec3 pivot_;
  std::vector<Eigen::Quaterniond> key_rotation_;
  Vec3 bound_centre_ = Vec3::Zero();
  double bound_radius_ = std::numeric_limits<double>::infinity();
};

// Signed distance to a collider's offset surface (thickness included: phi < 0 is inside it),
// the outward normal there and the velocity of the collider's surface at that point, in world
// coordinates, for solvers that turn contacts into constraints.
struct ContactQuery {
  double phi;
  Vec3 normal;
  Vec3 velocity;
};

// All colliders of a scene, in scene order, with the poses of the current step.
class ColliderSet {
 public:
  ColliderSet(const std::vector<ColliderSettings>& colliders, const std::string& base_dir,
              const std::string& source);
  bool empty() const { return colliders_.empty(); }
  std::size_t size() const { return colliders_.size(); }
  const Collider& operator[](std::size_t c) const { return colliders_[c]; }

  // The step from t0 to t1: poses at both ends.
  void begin_step(double t0, double t1);
  // Forgets the clearances cached per particle (a speed-up whose bits depend on the run's
  // history): a checkpoint starts the run afresh from what it holds.
  void forget_clearances() {
    for (auto& c : clearance_) c.clear();
  }
  // At the end pose of the step.
  ContactQuery query(std::size_t c, const Vec3& x) const;
  // True when the point is surely outside collider c's offset surface at the end pose (beyond
  // the bounding sphere of the shape plus its thickness, or above a still plane): a test on
  // plain numbers, much cheaper than `query`.
  bool point_clear(std::size_t c, double x, double y, double z) const {
    if (quick_[c].kind != QuickTest::Kind::kNone) return path_clear(c, x, y, z, x, y, z);
    const Eigen::Vector4d& b = bound1_[c];
    const double dx = x - b[0], dy = y - b[1], dz = z - b[2];
    return dx * dx + dy * dy + dz * dz > b[3];
  }
  // Resolves contacts after a solver step that moved particles from (px, py, pz) to s.x: each
  // particle's path is tested against each collider (continuous: the first crossing of the
  // offset surface along the path, so that nothing tunnels), pushed out, and given the contact
  // response (restitution, static and kinetic Coulomb friction relative to the collider's
  // moving surface). Particles are independent: the pass runs on `threads` threads.
  void collide(State& s, const std::vector<double>& px, const std::vector<double>& py,
               const std::vector<double>& pz, bool continuous, int threads);
  // The same, without the swept test, for the listed particles only (those that something
  // after the first pass moved).
  void collide_some(State& s, const std::vector<double>& px, const std::vector<double>& py,
                    const std::vector<double>& pz, const std::vector<std::int32_t>& particles);
  // Free particles deeper than the thickness, i.e. inside a collider's surface (by 1 nm).
  std::size_t count_penetrations(const State& s) const;

 private:
  void collide_one(std::size_t c, State& s, std::size_t i, const Vec3& p0, bool continuous);
  void respond(std::size_t c, State& s, std::size_t i, const Vec3& a, Vec3 b, const Vec3& n,
               double phi) const;
  std::vector<Collider> colliders_;
  std::vector<Pose> pose0_, pose1_;
  // For a collider that stands still this step, a test on plain numbers in world coordinates
  // that a path a -> b stays clear of its offset surface: outside the bounding sphere (kBall:
  // centre x, y, z and squared reach r) or above the plane (kAbovePlane: unit normal x, y, z
  // and the height r the path must keep); kNone: no such test, always run the full one.
  struct QuickTest {
    enum class Kind : std::uint8_t { kNone, kBall, kAbovePlane };
    Kind kind = Kind::kNone;
    double x = 0.0, y = 0.0, z = 0.0, r = 0.0;
  };
  bool path_clear(std::size_t c, double ax, double ay, double az, double bx, double by,
                  double bz) const;
  std::vector<QuickTest> quick_;
  std::vector<Eigen::Vector4d> bound1_;  // world bounding sphere at pose1: centre, squared radius
  double dt_ = 0.0;
  // Cached clearance for costly shapes, per collider and particle: the shape-frame point where
  // the offset distance was last measured (xyz) and that distance (w). A path that stays inside
  // the ball it defines cannot touch the shape.
  std::vector<std::vector<Eigen::Vector4d>> clearance_;
};

}  // namespace drape::detail
