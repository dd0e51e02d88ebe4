#pragma once
#include "solvers/projective_factor.h"
#include "solvers/solver.h"

#include <cstdint>
#include <vector>

namespace drape {

// Backward Euler solved by local-global iterations on a prefactored matrix (Projective
// Dynamics); see projective.cpp.
class Projective final : public Solver {
 public:
  explicit Projective(const SolverOptions& options) : iterations_(options.pd_iterations) {}
  void prepare(const Model& model, const Kinematics& kinematics, StepContext& ctx) override;
  void advance(const Model& model, State& state, StepContext& ctx) override;
  // The Chebyshev iteration's previous iterate, which the next step's first updates read.
  void save(detail::BinaryWriter& out) const override;
  void load(detail::BinaryReader& in) override;

  // The factor's size, for the benchmarks: nonzeros of L and bytes held.
  std::size_t factor_nonzeros() const { return factor_.nonzeros(); }
  std::size_t factor_bytes() const { return factor_.bytes(); }

 private:
  void refactor_if_needed(const Model& m, const State& s, const StepContext& ctx);
  void add_bending(const Model& m, double h);
  void predict(const Model& m, const State& s, const StepContext& ctx);
  double residual(const Model& m, State& s, StepContext& ctx);
  void place(const Model& m, State& s, double h);
  void contacts(const Model& m, const StepContext& ctx);
  void add_contact(const StepContext& ctx, std::ptrdiff_t i, double* r);

  int iterations_ = 10;  // local-global iterations per step
  detail::LaplacianSystem system_;
  detail::SparseFactor factor_;
  bool factored_ = false;
  double factored_dt_ = -1.0;
  std::size_t factored_broken_ = 0;
  std::vector<std::uint8_t> factored_fixed_;
  // Per particle: the start of the step, the velocity iterate and its correction (3 per
  // particle, interleaved), the best iterate, and the solve's scratch.
  std::vector<double> x0_, v0_, v_, dv_, v_best_, v_prev_, work_;
  std::vector<double> diagonal_;  // kg, A's diagonal (friction's bound)
  double total_mass_ = 0.0;       // kg
  // Contacts of the last iterate: the collider (-1 none), its normal and surface velocity.
  std::vector<std::int32_t> contact_;
  std::vector<Vec3> contact_normal_, contact_velocity_;
  std::vector<double> impulse_;  // kg m/s, the normal impulse the collider supplies
};

}  // namespace drape
