// Cloth against its own triangles: vertex-triangle and edge-edge proximity with a thickness
// (Bridson, Fedkiw & Anderson 2002, "Robust treatment of collisions, contact and friction for
// cloth animation", section 7), as position corrections plus inelastic impulses with Coulomb
// friction, and the exact count of intersecting triangle pairs for the statistics.
#pragma once

#include <drape/model.h>
#include <drape/settings.h>
#include <drape/state.h>

#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace drape::detail {

struct Box {
  Vec3 lo, hi;
};

// A uniform grid of cells hashed into a fixed table (Teschner et al. 2003, "Optimized spatial
// hashing for collision detection of deformable objects"): each item is entered in the cell of
// its box's low corner, cells being as large as the largest box. Rebuilt in place: no
// allocation once the table has grown.
class SpatialHash {
 public:
  void build(const std::vector<Box>& boxes, double cell);
  // Items whose box may hold point p (the caller tests the box).
  template <class F>
  void for_each_at(const Vec3& p, F f) const;
  // Items whose box may overlap `box` (the caller tests the boxes).
  template <class F>
  void for_each_near(const Box& box, F f) const;
  // Every unordered pair of overlapping boxes once (i < j), for i in [begin, end).
  template <class F>
  void for_each_overlap(const std::vector<Box>& boxes, std::size_t begin, std::size_t end,
                        F f) const;

 private:
  struct Cell {
    std::int64_t key;
    std::int32_t item;
  };
  std::int64_t cell_of(double x) const;
  std::int64_t key(const Vec3& p) const;
  std::int64_t key(std::int64_t i, std::int64_t j, std::int64_t k) const;
  std::size_t bucket(std::int64_t key) const;
  double inv_cell_ = 1.0;
  std::vector<std::int32_t> start_;  // per bucket, into entries_
  std::vector<Cell> entries_, sorted_;
  std::vector<std::int32_t> fill_, next_;
};

// Triangle pairs that share no vertex and intersect (an edge of one crosses the other), by
// orientation tests on the positions.
std::size_t count_self_intersections(const Model& model, const State& state);

class SelfCollision {
 public:
  SelfCollision(const Model& model, const CollisionSettings& settings);
  // The mesh changed (tearing split it): edges and scratch follow.
  void topology_changed(const Model& model);
  // After the solver and the colliders: pairs closer than the thickness are pushed apart along
  // the side they were on at the start of the step (p0), their approach is stopped and
  // friction acts on their relative sliding. Serial Gauss-Seidel sweeps: the same bits for any
  // thread count.
  void resolve(const Model& model, State& s, const std::vector<double>& px,
               const std::vector<double>& py, const std::vector<double>& pz, int threads);
  std::size_t candidate_rebuilds() const { return rebuilds_; }
  // Vertex-triangle and edge-edge pairs in the candidate list.
  std::size_t candidate_pairs() const { return (vt_pairs_.size() + ee_pairs_.size()) / 2; }
  // Particles the last resolve moved, each once.
  const std::vector<std::int32_t>& touched() const { return touched_; }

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
  void build_tree(const Model& model);
  void refit(const Model& m, const State& s);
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
  void rebuild(const Model& model, const State& s);
  // One pair's contact: the depth it corrected, or -1 when it is not within the thickness.
  // `side` is the vertex's side of the triangle at the start of the step (0: not found yet).
  double vertex_triangle(const Model& m, State& s, std::int32_t p, std::int32_t t,
                         const std::vector<double>& px, const std::vector<double>& py,
                         const std::vector<double>& pz, double& side);
  double edge_edge(State& s, std::int32_t e, std::int32_t f, const std::vector<double>& px,
                   const std::vector<double>& py, const std::vector<double>& pz);
  void apply(State& s, const std::int32_t* idx, const double* w, int count, const Vec3& n,
             double depth);

  CollisionSettings settings_;
  double reach_ = 0.0;               // thickness + margin: pairs nearer than this are candidates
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
  std::vector<std::int32_t> vt_pairs_, ee_pairs_;  // candidates, 2 ints each
  struct VtActive {
    std::size_t k;  // into vt_pairs_
    double side;
  };
  std::vector<VtActive> vt_active_;  // this step's pairs within the thickness
  std::vector<std::size_t> ee_active_;
  std::vector<double> built_x_, built_y_, built_z_;  // positions at the last rebuild
  std::size_t rebuilds_ = 0;
  std::vector<std::uint8_t> near_;  // per candidate: within the thickness now
  // Per vertex: distance travelled since the rebuild (and where it was at the last step); per
  // candidate: the travel of its four vertices below which it cannot be within the thickness.
  std::vector<double> travel_, last_x_, last_y_, last_z_, slack_;
  int threads_ = 1;
  std::vector<std::int32_t> touched_;  // particles moved this step, in the order first moved
  std::vector<std::uint8_t> mark_;     // per particle: in touched_
};

}  // namespace drape::detail
