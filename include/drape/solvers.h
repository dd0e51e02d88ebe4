// The solvers `simulation.solver` names, and what each one is: the traits that the scene
// loader, the memory check and the tools ask of a solver, kept on the solver's own entry of
// the list (src/solvers/registry.cpp) instead of comparisons of its name.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace drape {

// What FrameStats::solver_iterations counts for a solver.
enum class SolverIterations {
  kNone,               // the explicit integrators: one force evaluation a step
  kConjugateGradient,  // implicit-euler: CG iterations, to cg_tolerance
  kLocalGlobal,        // projective: local-global iterations, until converged or pd_iterations
  kSweeps,             // xpbd: constraint sweeps, `iterations` a step
};

struct SolverTraits {
  const char* name;     // what simulation.solver takes
  const char* summary;  // one line for `drape info` and the viewer
  // Stable and accurate at a step or two a frame (the scaling benchmark's solvers).
  bool large_steps = false;
  // Takes constraints: infinite stiffness (inextensible cloth) and tethers.
  bool constraints = false;
  SolverIterations iterations = SolverIterations::kNone;
  // B, the memory a grid run holds per particle with this solver: model, state, step buffers,
  // the solver's own and the OBJ frame's text (the scene loader's memory check).
  double bytes_per_particle = 0.0;
};

// Every solver, in the order `drape info` and the viewer list them.
const std::vector<SolverTraits>& solvers();
// The solver named `name`, or nullptr.
const SolverTraits* find_solver(std::string_view name);
// Their names, in the same order.
std::vector<std::string> solver_names();

}  // namespace drape
