// Progressive tearing: an edge of the triangle mesh tears when the membrane's tension across it
// passes the fabric's strength (N/m), so the tearing load per unit width is the same at any
// resolution. Each triangle's stress comes from its deformation: F = Ds Dm^-1 (the deformed
// edges over the rest ones, in a rest frame whose first axis is the warp), Green strain
// E = (F^T F - I) / 2, and sigma = [S_warp E_uu, G 2E_uv; G 2E_uv, S_weft E_vv] with the
// material's stretch and shear moduli (N/m), the continuum the springs stand for (model.cpp).
// Cracks start from the cloth's border and grow from crack tips (Splitter::may_grow) only. At
// such a particle the stress is its triangles' stresses averaged by area; where the largest
// principal stress sigma_1, along d, passes the strength S(d) = S_warp d_u^2 + S_weft d_v^2
// (pulling along the warp breaks warp yarns), the edge from the particle that runs most nearly
// across d accumulates damage at (v / l) min(1, (sigma_1 / S - 1) / 0.1), v the crack speed and
// l the edge's rest length (1 cm for an edge from the border, where cracks start), and tears
// when the damage reaches 1, never more than max_per_step edges in one step, the most overloaded
// first. A crack tip, loaded far above the strength, so advances by about one edge per l / v: the
// crack runs at up to v whatever the grid, growing from the stress concentration at its tip, edge
// by edge, while edges just over their strength take many times longer.
#pragma once

#include <drape/model.h>
#include <drape/settings.h>
#include <drape/state.h>

#include "io/binary.h"
#include "tearing/split.h"

#include <vector>

namespace drape::detail {

class ProgressiveTearing {
 public:
  ProgressiveTearing(const Model& model, const Settings& settings);
  // The slots to cut this step, most overloaded first, and their loads (N/m).
  void select(const Model& model, const State& state, const Splitter& splitter, double dt,
              std::vector<std::int32_t>& slots, std::vector<double>& loads);
  // What carries from step to step (damage, the stress that tore each edge), for checkpoints.
  void save(BinaryWriter& out) const;
  void load(BinaryReader& in);

 private:
  // Where a particle's principal stress passes the strength across it.
  struct Overload {
    double sigma1;  // N/m, the largest principal stress
    double du, dv;  // its direction in the warp frame
    double ratio;   // sigma1 over the strength across that direction, > 1
  };
  void compute_stresses(const Model& m, const State& s);
  bool overload_at(const Splitter& splitter, std::int32_t p, Overload& out) const;
  std::size_t crack_edge(const Model& m, const Splitter& splitter, std::int32_t p,
                         const Overload& o);
  bool cuts_off_scrap(const Splitter& splitter, std::size_t slot, std::size_t other);
  void grow_damage(const Splitter& splitter, std::int32_t p, std::size_t slot, const Overload& o,
                   double dt);
  void take_most_overloaded(std::vector<std::int32_t>& slots, std::vector<double>& loads);

  struct Rest {
    double inv[4];     // Dm^-1, row-major 2x2
    double length[3];  // m, rest length of each edge slot
    double n[3][2];    // unit in-plane normal of each edge slot, in the warp frame
  };
  std::vector<Rest> rest_;
  std::vector<double> sigma_;   // per triangle: s_uu, s_vv, s_uv (N/m)
  std::vector<double> damage_;  // per slot (the lower slot of each edge)
  std::vector<std::pair<double, std::int32_t>> candidates_;
  std::vector<std::int32_t> scratch_;
  std::vector<double> sigma1_of_;        // per slot: the stress that tore it
  std::vector<std::uint32_t> stamp_of_;  // per slot: the select() that last looked at it
  std::uint32_t stamp_ = 0;
  double stretch_warp_, stretch_weft_, shear_, strength_warp_, strength_weft_, crack_speed_;
  int max_per_step_;
  int threads_;                                // OpenMP threads, 0 = the runtime's default
  static constexpr std::size_t kGrain = 2048;  // triangles below which one thread does it
};

}  // namespace drape::detail
