#pragma once
#include "solvers/solver.h"
namespace drape {
class SymplecticEuler final : public Solver {
 public:
  void advance(const Model& model, State& state, StepContext& ctx) override;
};
}  // namespace drape
