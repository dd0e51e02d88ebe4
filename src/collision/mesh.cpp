// A closed triangle mesh as a collider: the distance is to the closest triangle, found with a
// bounding-volume hierarchy (median split on the longest axis, four triangles per leaf, searched
// nearest box first); its sign is that of (p - closest) . N with N the angle-weighted pseudo-normal
// of the feature the closest point lies on (Baerentzen & Aanaes 2005, "Signed distance
// computation using the angle weighted pseudonormal"), which is exact for a closed mesh.
//
// Written by hand rather than taken from a library: Debian's Embree has no signed distance, and
// OpenVDB's level sets sample the distance on a grid, which rounds a 1 cm thin board to its
// voxels; an exact BVH query is a few hundred lines and costs microseconds.
#include <drape/error.h>

#include "collision/collider.h"
#include "collision/mesh_check.h"
#include "io/assets.h"
#include "io/obj_reader.h"

#include <fmt/format.h>
#include <algorithm>
#include <map>
#include <numeric>
#include <utility>

namespace drape::detail {

Vec3 closest_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c,
                         TriangleFeature& feature, Vec3& weights) {
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0.0 && d2 <= 0.0)
    return feature = TriangleFeature::kVertexA, weights = {1.0, 0.0, 0.0}, a;
  const Vec3 bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0.0 && d4 <= d3)
    return feature = TriangleFeature::kVertexB, weights = {0.0, 1.0, 0.0}, b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) {
    const double t = d1 / (d1 - d3);
    return feature = TriangleFeature::kEdgeAB, weights = {1.0 - t, t, 0.0}, a + t * ab;
  }
  const Vec3 cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0.0 && d5 <= d6)
    return feature = TriangleFeature::kVertexC, weights = {0.0, 0.0, 1.0}, c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) {
    const double t = d2 / (d2 - d6);
    return feature = TriangleFeature::kEdgeCA, weights = {1.0 - t, 0.0, t}, a + t * ac;
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0) {
    const double t = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return feature = TriangleFeature::kEdgeBC, weights = {0.0, 1.0 - t, t}, b + t * (c - b);
  }
  const double denom = 1.0 / (va + vb + vc);
  const double v = vb * denom, w = vc * denom;
  feature = TriangleFeature::kFace;
  weights = {1.0 - v - w, v, w};
  return a + ab * v + ac * w;
}

Vec3 closest_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c,
                         TriangleFeature& feature) {
  Vec3 weights;
  return closest_on_triangle(p, a, b, c, feature, weights);
}

MeshShape::MeshShape(std::vector<Vec3> vertices, std::vector<std::int32_t> triangles,
                     const std::string& who)
    : vertices_(std::move(vertices)), triangles_(std::move(triangles)) {
  check_closed_mesh(vertices_, triangles_, who);
  const std::size_t nt = triangles_.size() / 3;
  face_normal_.resize(nt);
  vertex_normal_.assign(vertices_.size(), Vec3::Zero());
  edge_normal_.assign(3 * nt, Vec3::Zero());
  std::map<std::pair<std::int32_t, std::int32_t>, std::vector<std::int32_t>> edges;
  for (std::size_t t = 0; t < nt; ++t) {
    const std::int32_t* v = &triangles_[3 * t];
    const Vec3 n = (vertices_[v[1]] - vertices_[v[0]]).cross(vertices_[v[2]] - vertices_[v[0]]);
    face_normal_[t] = n.normalized();
    for (int k = 0; k < 3; ++k) {
      const std::int32_t i = v[k], j = v[(k + 1) % 3], l = v[(k + 2) % 3];
      const Vec3 e1 = (vertices_[j] - vertices_[i]).normalized();
      const Vec3 e2 = (vertices_[l] - vertices_[i]).normalized();
      vertex_normal_[i] += std::acos(std::clamp(e1.dot(e2), -1.0, 1.0)) * face_normal_[t];
      edges[{std::min(i, j), std::max(i, j)}].push_back(std::int32_t(3 * t + k));
    }
  }
  for (const auto& [edge, sides] : edges) {
    const Vec3 n = face_normal_[sides[0] / 3] + face_normal_[sides[1] / 3];
    for (std::int32_t s : sides) edge_normal_[std::size_t(s)] = n;
  }
  order_.resize(nt);
  std::iota(order_.begin(), order_.end(), 0);
  centroid_.resize(nt);
  for (std::size_t t = 0; t < nt; ++t)
    centroid_[t] = (vertices_[triangles_[3 * t]] + vertices_[triangles_[3 * t + 1]] +
                    vertices_[triangles_[3 * t + 2]]) /
                   3.0;
  nodes_.reserve(2 * nt / 4 + 2);
  build(0, std::int32_t(nt));
}

std::int32_t MeshShape::build(std::int32_t first, std::int32_t count) {
  const std::int32_t index = std::int32_t(nodes_.size());
  nodes_.push_back({});
  Vec3 lo = Vec3::Constant(1e300), hi = Vec3::Constant(-1e300);
  Vec3 clo = lo, chi = hi;
  for (std::int32_t k = first; k < first + count; ++k) {
    const std::int32_t t = order_[std::size_t(k)];
    for (int j = 0; j < 3; ++j) {
      lo = lo.cwiseMin(vertices_[triangles_[3 * t + j]]);
      hi = hi.cwiseMax(vertices_[triangles_[3 * t + j]]);
    }
    clo = clo.cwiseMin(centroid_[t]);
    chi = chi.cwiseMax(centroid_[t]);
  }
  nodes_[index].lo = lo;
  nodes_[index].hi = hi;
  if (count <= 4) {
    nodes_[index].first = first;
    nodes_[index].count = count;
    return index;
  }
  int axis = 0;
  (chi - clo).maxCoeff(&axis);
  const std::int32_t half = count / 2;
  std::nth_element(order_.begin() + first, order_.begin() + first + half,
                   order_.begin() + first + count, [this, axis](std::int32_t a, std::int32_t b) {
                     return centroid_[a][axis] < centroid_[b][axis] ||
                            (centroid_[a][axis] == centroid_[b][axis] && a < b);
                   });
  nodes_[index].count = 0;
  build(first, half);
  const std::int32_t right = build(first + half, count - half);
  nodes_[index].right = right;
  return index;
}

// Triangle t's pseudo-normal at a feature: the face normal, or the angle-weighted normal of the
// vertex or edge.
const Vec3& MeshShape::pseudo_normal(std::size_t t, TriangleFeature feature) const {
  switch (feature) {
    case TriangleFeature::kFace:
      return face_normal_[t];
    case TriangleFeature::kVertexA:
      return vertex_normal_[triangles_[3 * t]];
    case TriangleFeature::kVertexB:
      return vertex_normal_[triangles_[3 * t + 1]];
    case TriangleFeature::kVertexC:
      return vertex_normal_[triangles_[3 * t + 2]];
    case TriangleFeature::kEdgeAB:
      return edge_normal_[3 * t];
    case TriangleFeature::kEdgeBC:
      return edge_normal_[3 * t + 1];
    case TriangleFeature::kEdgeCA:
      return edge_normal_[3 * t + 2];
  }
  return face_normal_[t];
}

SurfaceQuery MeshShape::distance(const Vec3& p) const {
  auto box_distance2 = [&p](const Node& n) {
    return (n.lo - p).cwiseMax(0.0).cwiseMax(p - n.hi).squaredNorm();
  };
  double best = 1e300;
  Vec3 best_point = p;
  std::int32_t best_triangle = 0;
  TriangleFeature best_feature = TriangleFeature::kFace;
  std::int32_t stack[64];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node& node = nodes_[std::size_t(stack[--top])];
    if (box_distance2(node) >= best) continue;
    if (node.count > 0) {
      for (std::int32_t k = node.first; k < node.first + node.count; ++k) {
        const std::int32_t t = order_[std::size_t(k)];
        TriangleFeature feature;
        const Vec3 q =
            closest_on_triangle(p, vertices_[triangles_[3 * t]], vertices_[triangles_[3 * t + 1]],
                                vertices_[triangles_[3 * t + 2]], feature);
        const double d2 = (p - q).squaredNorm();
        if (d2 < best) best = d2, best_point = q, best_triangle = t, best_feature = feature;
      }
      continue;
    }
    const std::int32_t left = std::int32_t(&node - nodes_.data()) + 1, right = node.right;
    const bool left_first =
        box_distance2(nodes_[std::size_t(left)]) <= box_distance2(nodes_[std::size_t(right)]);
    stack[top++] = left_first ? right : left;  // the nearer child is popped first
    stack[top++] = left_first ? left : right;
  }
  const std::size_t t = std::size_t(best_triangle);
  const Vec3 pseudo = pseudo_normal(t, best_feature);
  const Vec3 r = p - best_point;
  const double d = std::sqrt(best);
  const double sign = r.dot(pseudo) < 0.0 ? -1.0 : 1.0;
  if (d < 1e-12) return {0.0, pseudo.normalized()};
  return {sign * d, sign * r / d};
}

namespace {

// A mesh file from the scene, scaled, at the scene's `center`, turned by its `rotation`.
class MeshCollider final : public Shape {
 public:
  MeshCollider(const ColliderSettings& c, const ShapeSource& from)
      : pose_{rotation_xyz(c.rotation), c.center} {
    const TriangleMesh m = read_obj_asset(from.base_dir, c.mesh, from.source);
    std::vector<Vec3> v = m.positions;
    for (Vec3& p : v) p *= c.scale;
    mesh_ = std::make_unique<MeshShape>(std::move(v), m.triangles, c.mesh);
    Eigen::AlignedBox3d box;
    for (const Vec3& p : mesh_->vertices()) box.extend(p);
    bound_centre_ = box.center();
    for (const Vec3& p : mesh_->vertices())
      bound_radius_ = std::max(bound_radius_, (p - bound_centre_).norm());
  }
  SurfaceQuery distance(const Vec3& p) const override { return mesh_->distance(p); }
  Pose placement() const override { return pose_; }
  Vec3 pivot() const override { return pose_.t; }
  Vec3 bound_centre() const override { return bound_centre_; }
  double bound_radius() const override { return bound_radius_; }
  const MeshShape* mesh() const override { return mesh_.get(); }
  // One normal per face: collider meshes have sharp edges.
  void tessellate(SurfaceMesh& m) const override {
    const std::vector<Vec3>& v = mesh_->vertices();
    const std::vector<std::int32_t>& t = mesh_->triangles();
    for (std::size_t k = 0; k + 2 < t.size(); k += 3) {
      const Vec3 &a = v[std::size_t(t[k])], &b = v[std::size_t(t[k + 1])],
                 &c = v[std::size_t(t[k + 2])];
      Vec3 n = (b - a).cross(c - a);
      n = n.norm() > 0.0 ? n.normalized() : Vec3::UnitY();
      const auto first = std::int32_t(m.positions.size() / 3);
      for (const Vec3* p : {&a, &b, &c}) push_vertex(m, *p, n);
      m.triangles.insert(m.triangles.end(), {first, first + 1, first + 2});
    }
  }

 private:
  Pose pose_;
  std::unique_ptr<MeshShape> mesh_;
  Vec3 bound_centre_ = Vec3::Zero();
  double bound_radius_ = 0.0;
};

}  // namespace

std::unique_ptr<Shape> make_mesh(const ColliderSettings& c, const ShapeSource& from) {
  return std::make_unique<MeshCollider>(c, from);
}

}  // namespace drape::detail
