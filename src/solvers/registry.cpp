#include <drape/error.h>

#include "solvers/explicit_euler.h"
#include "solvers/implicit_euler.h"
#include "solvers/projective.h"
#include "solvers/solver.h"
#include "solvers/step_choice.h"
#include "solvers/symplectic_euler.h"
#include "solvers/verlet.h"
#include "solvers/xpbd.h"

#include <fmt/format.h>
#include <type_traits>

namespace drape {

namespace {

template <class T>
std::unique_ptr<Solver> make(const SolverOptions& options) {
  if constexpr (std::is_constructible_v<T, const SolverOptions&>)
    return std::make_unique<T>(options);
  else
    return std::make_unique<T>();
}

// XPBD's sweeps in the precision asked for.
std::unique_ptr<Solver> make_xpbd(const SolverOptions& options) {
  if (options.double_precision) return std::make_unique<Xpbd<double>>(options);
  return std::make_unique<Xpbd<float>>(options);
}

// Bytes per particle: the growth of a one-frame run's peak resident set from a 128^2 to a 384^2
// and a 640^2 grid of the drape scene (projective: 128^2 to 384^2 of the peer scene, whose
// factor's fill grows with the grid).
const SolverEntry kSolvers[] = {
    {{"symplectic-euler", "semi-implicit Euler, the report's (default)", false, false,
      SolverIterations::kNone, 1500.0},
     make<SymplecticEuler>,
     explicit_substeps},
    {{"explicit-euler", "forward Euler, first order, gains energy", false, false,
      SolverIterations::kNone, 1500.0},
     make<ExplicitEuler>,
     forward_euler_substeps},
    {{"verlet", "velocity Verlet, second order", false, false, SolverIterations::kNone, 1500.0},
     make<VelocityVerlet>,
     explicit_substeps},
    {{"implicit-euler", "backward Euler with filtered PCG (Baraff-Witkin), large steps", true,
      false, SolverIterations::kConjugateGradient, 2100.0},
     make<ImplicitEuler>,
     implicit_substeps},
    {{"xpbd", "extended position-based dynamics, coloured constraints, small steps", false, true,
      SolverIterations::kSweeps, 1800.0},
     make_xpbd,
     xpbd_substeps},
    {{"projective", "backward Euler by local-global steps on a prefactored matrix, large steps",
      true, false, SolverIterations::kLocalGlobal, 3900.0},
     make<Projective>,
     projective_substeps},
};

}  // namespace

std::span<const SolverEntry> solver_registry() {
  return kSolvers;
}

SolverOptions SolverOptions::from(const SimulationSettings& simulation) {
  return {simulation.cg_tolerance,
          simulation.cg_max_iterations,
          simulation.iterations,
          simulation.tethers,
          simulation.precision == "double",
          simulation.pd_iterations,
          simulation.preconditioner == "cholesky"};
}

const SolverEntry& solver_entry(std::string_view name) {
  for (const SolverEntry& e : kSolvers)
    if (name == e.traits.name) return e;
  throw Error(ErrorKind::kInput, fmt::format("unknown solver '{}'", name));
}

std::unique_ptr<Solver> make_solver(std::string_view name, const SolverOptions& options) {
  return solver_entry(name).make(options);
}

const std::vector<SolverTraits>& solvers() {
  static const std::vector<SolverTraits> traits = [] {
    std::vector<SolverTraits> list;
    for (const SolverEntry& e : kSolvers) list.push_back(e.traits);
    return list;
  }();
  return traits;
}

const SolverTraits* find_solver(std::string_view name) {
  for (const SolverTraits& t : solvers())
    if (name == t.name) return &t;
  return nullptr;
}

std::vector<std::string> solver_names() {
  std::vector<std::string> names;
  for (const SolverTraits& t : solvers()) names.emplace_back(t.name);
  return names;
}

}  // namespace drape
