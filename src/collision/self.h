// Cloth against its own triangles: vertex-triangle and edge-edge proximity with a thickness
// (Bridson, Fedkiw & Anderson 2002, "Robust treatment of collisions, contact and friction for
// cloth animation", section 7), as position corrections plus inelastic impulses with Coulomb
// friction. The candidate pairs come from self_candidates.h; the exact count of intersecting
// triangle pairs for the statistics is in self_intersections.h.
#pragma once

#include <drape/model.h>
#include <drape/settings.h>
#include <drape/state.h>

#include "collision/self_candidates.h"
#include "collision/self_geometry.h"
#include "collision/self_intersections.h"

#include <cstdint>
#include <vector>

namespace drape::detail {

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
  std::size_t candidate_rebuilds() const { return candidates_.rebuilds(); }
  // Vertex-triangle and edge-edge pairs in the candidate list.
  std::size_t candidate_pairs() const {
    return (candidates_.vertex_triangle().size() + candidates_.edge_edge().size()) / 2;
  }
  // Particles the last resolve moved, each once.
  const std::vector<std::int32_t>& touched() const { return touched_; }

 private:
  void clear_touched(std::size_t particles);
  void add_travel(const State& s, bool rebuilt);
  void find_near(const Model& m, const State& s);
  void near_vertex_triangle(const Model& m, const State& s, std::size_t k);
  void near_edge_edge(const State& s, std::size_t k);
  void first_sweep(const Model& m, State& s, const Positions& start);
  void settle(const Model& m, State& s, const Positions& start);
  // One pair's contact: the depth it corrected, or -1 when it is not within the thickness.
  // `side` is the vertex's side of the triangle at the start of the step (0: not found yet).
  double vertex_triangle(const Model& m, State& s, std::int32_t p, std::int32_t t,
                         const Positions& start, double& side);
  double edge_edge(State& s, std::int32_t e, std::int32_t f, const Positions& start);
  void apply(State& s, const std::int32_t* idx, const double* w, int count, const Vec3& n,
             double depth);

  CollisionSettings settings_;
  SelfCandidates candidates_;
  int threads_ = 1;
  struct VtActive {
    std::size_t k;  // into the vertex-triangle candidates
    double side;
  };
  std::vector<VtActive> vt_active_;     // this step's pairs within the thickness
  std::vector<std::size_t> ee_active_;  // into the edge-edge candidates
  std::vector<std::uint8_t> near_;      // per candidate: within the thickness now
  // Per vertex: distance travelled since the rebuild (and where it was at the last step); per
  // candidate: the travel of its four vertices below which it cannot be within the thickness.
  std::vector<double> travel_, last_x_, last_y_, last_z_, slack_;
  std::vector<std::int32_t> touched_;  // particles moved this step, in the order first moved
  std::vector<std::uint8_t> mark_;     // per particle: in touched_
};

}  // namespace drape::detail
