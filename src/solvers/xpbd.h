#pragma once
#include "solvers/solver.h"

#include <cstdint>
#include <vector>

namespace drape {

// XPBD with graph-coloured distance constraints and contact constraints; see xpbd.cpp.
class Xpbd final : public Solver {
 public:
  void prepare(const Model& model, StepContext& ctx) override;
  void advance(const Model& model, State& state, StepContext& ctx) override;
  void evaluate_forces(const Model& model, const State& state, StepContext& ctx) override;

 private:
  void predict(const Model& m, State& s, const StepContext& ctx);
  template <class Kernel>
  void for_each_colour(const StepContext& ctx, Kernel kernel) const;
  void solve_contacts(State& s, const StepContext& ctx);
  void solve_spring(const Model& m, State& s, std::int32_t e);
  void refresh_compliance(const State& s, double h);
  void damp_spring(const Model& m, State& s, std::int32_t e, double h);

  std::vector<std::int32_t> order_;          // spring indices grouped by colour
  std::vector<std::int32_t> colour_offset_;  // colour c is order_[offset[c] .. offset[c+1])
  int serial_colour_ = -1;                   // the overflow colour (shares particles), or -1
  std::vector<double> lambda_;               // per spring, N*s^2: the step's multiplier
  std::vector<double> alpha_;                // per spring, 1/(k h^2) in m/N/s^2; -1 = inactive
  double compliance_dt_ = -1.0;              // the dt alpha_ was computed for
  std::size_t compliance_broken_ = 0;        // broken springs when alpha_ was computed
  std::vector<double> px_, py_, pz_;         // m, positions at the start of the step
};

}  // namespace drape
