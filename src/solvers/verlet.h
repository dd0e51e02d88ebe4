#pragma once
#include "solvers/solver.h"
namespace drape {
class VelocityVerlet final : public Solver {
 public:
  void advance(const Model& model, State& state, StepContext& ctx) override;
};
}  // namespace drape
