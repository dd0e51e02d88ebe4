#include <drape/error.h>
#include <drape/simulation.h>

#include "solvers/explicit_euler.h"
#include "solvers/implicit_euler.h"
#include "solvers/solver.h"
#include "solvers/symplectic_euler.h"
#include "solvers/verlet.h"
#include "solvers/xpbd.h"

#include <fmt/format.h>

namespace drape {

namespace {

template <class T>
std::unique_ptr<Solver> make() {
  return std::make_unique<T>();
}

const SolverEntry kSolvers[] = {
    {"symplectic-euler", "semi-implicit Euler, the report's (default)", make<SymplecticEuler>},
    {"explicit-euler", "forward Euler, first order, gains energy", make<ExplicitEuler>},
    {"verlet", "velocity Verlet, second order", make<VelocityVerlet>},
    {"implicit-euler", "backward Euler with filtered PCG (Baraff-Witkin), large steps",
     make<ImplicitEuler>},
    {"xpbd", "extended position-based dynamics, coloured constraints, small steps", make<Xpbd>},
};

}  // namespace

std::span<const SolverEntry> solver_registry() {
  return kSolvers;
}

std::unique_ptr<Solver> make_solver(std::string_view name) {
  for (const SolverEntry& e : kSolvers)
    if (name == e.name) return e.make();
  throw Error(ErrorKind::kInput, fmt::format("unknown solver '{}'", name));
}

std::vector<std::string> solver_names() {
  std::vector<std::string> names;
  for (const SolverEntry& e : kSolvers) names.emplace_back(e.name);
  return names;
}

}  // namespace drape
