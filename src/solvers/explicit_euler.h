#pragma once
#include "solvers/solver.h"
namespace drape {
class ExplicitEuler final : public Solver {
 public:
  void advance(const Model& model, State& state, StepContext& ctx) override;
};
}  // namespace drape
