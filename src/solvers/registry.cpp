#include <drape/error.h>

#include "solvers/explicit_euler.h"
#include "solvers/implicit_euler.h"
#include "solvers/projective.h"
#include "solvers/solver.h"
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

const SolverEntry kSolvers[] = {
    {"symplectic-euler", "semi-implicit Euler, the report's (default)", make<SymplecticEuler>},
    {"explicit-euler", "forward Euler, first order, gains energy", make<ExplicitEuler>},
    {"verlet", "velocity Verlet, second order", make<VelocityVerlet>},
    {"implicit-euler", "backward Euler with filtered PCG (Baraff-Witkin), large steps",
     make<ImplicitEuler>},
    {"xpbd", "extended position-based dynamics, coloured constraints, small steps", make_xpbd},
    {"projective", "backward Euler by local-global steps on a prefactored matrix, large steps",
     make<Projective>},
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

std::unique_ptr<Solver> make_solver(std::string_view name, const SolverOptions& options) {
  for (const SolverEntry& e : kSolvers)
    if (name == e.name) return e.make(options);
  throw Error(ErrorKind::kInput, fmt::format("unknown solver '{}'", name));
}

std::vector<std::string> solver_names() {
  std::vector<std::string> names;
  for (const SolverEntry& e : kSolvers) names.emplace_back(e.name);
  return names;
}

}  // namespace drape
