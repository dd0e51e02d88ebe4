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
  // Particles the last resolve moved, each once.
  const std::vector<std::int32_t>& touched() const { return touched_; }

 private:
  void rebuild(const Model& model, const State& s);
  bool vertex_triangle(const Model& m, State& s, std::int32_t p, std::int32_t t,
                       const std::vector<double>& px, const std::vector<double>& py,
                       const std::vector<double>& pz);
  bool edge_edge(State& s, std::int32_t e, std::int32_t f, const std::vector<double>& px,
                 const std::vector<double>& py, const std::vector<double>& pz);
  void apply(State& s, const std::int32_t* idx, const double* w, int count, const Vec3& n,
             double depth);

  CollisionSettings settings_;
  double reach_ = 0.0;               // thickness + margin: pairs nearer than this are candidates
  std::vector<std::int32_t> edges_;  // 2 per edge
  std::vector<Box> boxes_;
  SpatialHash hash_;
  std::vector<std::int32_t> vt_pairs_, ee_pairs_;    // candidates, 2 ints each
  std::vector<std::size_t> vt_active_, ee_active_;   // this step's pairs within the thickness
  std::vector<double> built_x_, built_y_, built_z_;  // positions at the last rebuild
  std::size_t rebuilds_ = 0;
  static constexpr std::size_t kChunks = 64;       // work units of a rebuild
  std::vector<std::vector<std::int32_t>> chunks_;  // their candidate lists
  std::vector<std::uint8_t> near_;                 // per candidate: within the thickness now
  int threads_ = 1;
  std::vector<std::int32_t> touched_;  // particles moved this step, in the order first moved
  std::vector<std::uint8_t> mark_;     // per particle: in touched_
};

}  // namespace drape::detail
