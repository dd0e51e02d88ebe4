// Self-collision's broad phase: the vertex-triangle and edge-edge pairs of the cloth that lie
// within the search reach (the thickness plus a margin), found by a walk of a tree of normal
// cones over the triangles (Provot 1997; Volino & Magnenat-Thalmann 1994), and kept while no
// vertex has moved more than half the margin since. The contact response (self.h) acts on them.
#pragma once

#include <drape/model.h>
#include <drape/settings.h>
#include <drape/state.h>

#include "collision/self_geometry.h"

#include <cstdint>
#include <vector>

namespace drape::detail {

class SelfCandidates {
 public:
  SelfCandidates(const Model& model, const CollisionSettings& settings);
  // The mesh changed (tearing split it): edges and tree follow, and the list is stale.
  void topology_changed(const Model& model);
  // Whether the list must be found again for positions s.
  bool stale(const State& s) const;
  // Every pair within the reach at positions s, on `threads` threads (the same list for any
  // thread count).
  void rebuild(const Model& model, const State& s, int threads);
  // Candidates, 2 ints each: (vertex, triangle) and (edge, edge).
  const std::vector<std::int32_t>& vertex_triangle() const { return vt_pairs_; }
  const std::vector<std::int32_t>& edge_edge() const { return ee_pairs_; }
  // Edge e's two particles.
  const std::int32_t* edge(std::int32_t e) const { return &edges_[2 * std::size_t(e)]; }
  std::size_t rebuilds() const { return rebuilds_; }

 private:
  // The tree over the triangles: built from the rest shape when the topology changes, refitted
  // (boxes and normal cones) at each candidate rebuild.
  struct Node {
    Box box;      // of its triangles, grown by half the reach
    Vec3 axis;    // normal cone: every triangle normal is within `half` of axis
    double half;  // radians; pi when it must be searched (a degenerate or unsafe triangle)
    std::int32_t first, count;  // its triangles: tree_tris_[first, first + count)
    std::int32_t right;         // second child (the first is the next node); -1 for a leaf
    std::int32_t border_first, border_count;  // its border vertices: borders_[first, + count)
  };
  struct Task {
    std::int32_t a, b;
  };
  struct Found {
    std::vector<std::int32_t> vt, ee;
  };
  static constexpr std::int32_t kTask = 128;  // triangles a side, at most, in a rebuild task
  void find_edges(const Model& model);
  void find_thin_limits(const Model& model);
  void build_tree(const Model& model);
  void find_borders(const Model& model);
  void refit(const Model& m, const State& s);
  void refit_triangles(const Model& m, const State& s);
  void mark_unsafe(const Model& m, std::size_t particles);
  void refit_leaf(const Model& m, Node& node) const;
  bool touching(const Node& a, const Node& b) const;
  bool apart(const Node& a, const Node& b) const;
  void plan(std::int32_t a, std::int32_t b);
  void self_test(const Model& m, const State& s, std::int32_t node, Found& out) const;
  void pair_test(const Model& m, const State& s, std::int32_t a, std::int32_t b, Found& out) const;
  void triangle_pair(const Model& m, const State& s, std::int32_t ta, std::int32_t tb,
                     Found& out) const;
  void vertex_candidate(const Model& m, const State& s, std::int32_t p, std::int32_t t,
                        Found& out) const;
  void edge_candidate(const Model& m, const State& s, std::int32_t e, std::int32_t f,
                      Found& out) const;

  double thickness_ = 0.0;           // metres
  double reach_ = 0.0;               // thickness + margin: pairs nearer than this are candidates
  int threads_ = 1;                  // of the current rebuild
  std::vector<std::int32_t> edges_;  // 2 per edge
  // Per triangle corner k: the edge from corner k to k + 1, and whether this triangle is the one
  // that tests it (each edge and each vertex is tested by exactly one of its triangles, so that
  // every candidate pair is met once).
  std::vector<std::int32_t> corner_edge_;
  std::vector<std::uint8_t> owns_;  // per triangle: bit k vertex k, bit 3 + k edge k
  // Squeezed triangles: a corner nearer its opposite edge than thin_limit2_ (squared, per
  // corner: the lesser of 1.16 reach and 0.7 of the rest height) makes every triangle around it
  // unsafe for the flat-patch test, which only holds for cloth that has not collapsed in its
  // own plane. (Two triangles at most 120 degrees apart keep a far corner at least 0.87 of
  // its height from the other one.)
  static constexpr double kThin = 1.16;
  std::vector<double> thin_limit2_;
  std::vector<std::uint8_t> thin_, unsafe_;  // per triangle: thin; per vertex: unsafe; refitted
  std::vector<Vec3> fan_;                    // per vertex: sum of its triangles' normals
  std::vector<Node> nodes_;
  std::vector<std::int32_t> tree_tris_;
  // Per node, sorted: its vertices that also belong to triangles outside it (two nodes are
  // joined when they share one).
  std::vector<std::int32_t> borders_;
  std::vector<Box> tri_box_;  // grown by half the reach
  std::vector<Task> tasks_;
  std::vector<Found> found_;  // per task; kept, so that a rebuild allocates nothing once grown
  std::vector<Vec3> tri_normal_;
  std::vector<std::int32_t> vt_pairs_, ee_pairs_;    // candidates, 2 ints each
  std::vector<double> built_x_, built_y_, built_z_;  // positions at the last rebuild
  std::size_t rebuilds_ = 0;
};

}  // namespace drape::detail
