// Progressive tearing: an edge of the triangle mesh tears when the membrane's tension across it
// passes the fabric's strength (N/m), so the tearing load per unit width is the same at any
// resolution. Each triangle's stress comes from its deformation: F = Ds Dm^-1 (the deformed
// edges over the rest ones, in a rest frame whose first axis is the warp), Green strain
// E = (F^T F - I) / 2, and sigma = [S_warp E_uu, G 2E_uv; G 2E_uv, S_weft E_vv] with the
// material's stretch and shear moduli (N/m), the continuum the springs stand for (model.cpp).
// The tension across an interior edge of rest normal n is n.sigma.n, averaged over its two
// triangles, against the strength S(n) = S_warp n_u^2 + S_weft n_v^2 (cutting across the warp
// breaks warp yarns). An overloaded edge of rest length l accumulates damage at
// (v / l) (1 - S / load), v the crack speed, and tears when the damage reaches 1, never more
// than max_per_step edges in one step, the most overloaded first. A crack tip, loaded far above
// the strength, so advances by about one edge per l / v: the crack runs at up to v whatever the
// grid, growing from the stress concentration at its tip, edge by edge, while edges just over
// their strength take many times longer.
#pragma once

#include <drape/model.h>
#include <drape/settings.h>
#include <drape/state.h>

#include "tearing/split.h"

#include <vector>

namespace drape::detail {

class ProgressiveTearing {
 public:
  ProgressiveTearing(const Model& model, const Settings& settings);
  // The slots to cut this step, most overloaded first, and their loads (N/m).
  void select(const Model& model, const State& state, const Splitter& splitter, double dt,
              std::vector<std::int32_t>& slots, std::vector<double>& loads);

 private:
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
