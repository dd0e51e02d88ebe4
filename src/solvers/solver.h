// The solver interface: one step of dt that evaluates forces and integrates. Kinematic
// particles (pins, scripted motion) have inverse mass 0 and a velocity set by the simulation
// before the step, so `x += dt * v` moves them exactly as scripted.
#pragma once

#include <drape/model.h>
#include <drape/state.h>

#include <memory>
#include <span>
#include <string_view>
#include <vector>

namespace drape {

// Per-step inputs and scratch, allocated once per simulation.
struct StepContext {
  double dt = 0.0;                // s
  Vec3 gravity{0.0, -9.81, 0.0};  // m/s^2
  double drag = 0.0;              // N*s/m^3, air drag per unit area
  std::vector<double> fx, fy, fz;        // N, total force on each particle (last evaluation)
  std::vector<double> spring_length;     // m, current length of each spring (last evaluation)
  bool have_forces = false;              // fx.. and spring_length hold a valid evaluation

  void allocate(const Model& model);
};

class Solver {
 public:
  virtual ~Solver() = default;
  virtual void advance(const Model& model, State& state, StepContext& ctx) = 0;
};

struct SolverEntry {
  const char* name;
  const char* summary;
  std::unique_ptr<Solver> (*make)();
};

// The one list of solvers; adding a solver adds a line to it (solvers/registry.cpp).
std::span<const SolverEntry> solver_registry();
std::unique_ptr<Solver> make_solver(std::string_view name);

// Gravity, air drag and the springs (Hooke plus damping along the spring) at the state's
// positions and velocities, into ctx.fx/fy/fz; also records each spring's length.
void compute_forces(const Model& model, const State& state, StepContext& ctx);

}  // namespace drape
