// The solver interface: one step of dt that evaluates forces and integrates. Kinematic
// particles (pins, scripted motion) have inverse mass 0 and a velocity set by the simulation
// before the step, so `x += dt * v` moves them exactly as scripted.
#pragma once

#include <drape/kinematics.h>
#include <drape/model.h>
#include <drape/settings.h>
#include <drape/solvers.h>
#include <drape/state.h>

#include "io/binary.h"

#include <memory>
#include <span>
#include <string_view>
#include <vector>

namespace drape {

namespace detail {
class ColliderSet;
}

// Forces of elements with several particles, per element and slot (fx[arity * k + slot]), and
// for each particle i the slots that act on it: slot[offset[i] .. offset[i+1]), in increasing
// order, so that a particle adds them up in a fixed order.
struct ElementForces {
  int arity = 0;
  std::vector<double> fx, fy, fz;
  std::vector<std::int32_t> offset, slot;
  // `particle(k, j)`: particle of element k's slot j.
  template <class Particle>
  void allocate(std::size_t particles, std::size_t elements, int element_arity, Particle particle) {
    arity = element_arity;
    const std::size_t slots = std::size_t(arity) * elements;
    for (auto* v : {&fx, &fy, &fz}) v->assign(slots, 0.0);
    offset.assign(particles + 1, 0);
    for (std::size_t k = 0; k < elements; ++k)
      for (int j = 0; j < arity; ++j) ++offset[std::size_t(particle(k, j)) + 1];
    for (std::size_t i = 0; i < particles; ++i) offset[i + 1] += offset[i];
    slot.assign(slots, 0);
    std::vector<std::int32_t> next(offset.begin(), offset.end() - 1);
    for (std::size_t k = 0; k < elements; ++k)
      for (int j = 0; j < arity; ++j)
        slot[std::size_t(next[std::size_t(particle(k, j))]++)] =
            std::int32_t(std::size_t(arity) * k + std::size_t(j));
  }
};

// What one step reads: set by the simulation before the step and constant during it.
struct StepInputs {
  double dt = 0.0;                // s, the run's time step
  Vec3 gravity{0.0, -9.81, 0.0};  // m/s^2 (the scene's, or Simulation::set_gravity's)
  double drag = 0.0;              // N*s/m^3, air drag per unit area
  int threads = 0;  // OpenMP threads of this step (the simulation's ThreadChoice); 0: all
  const detail::ColliderSet* colliders = nullptr;  // for solvers that constrain contacts
  bool need_spring_lengths = false;  // tearing is on: each step leaves spring_length/tension valid
};

// What the steps of a frame report: reset by the simulation at the start of a frame, written
// by each step (0 for the explicit solvers).
struct StepReport {
  long long solver_iterations = 0;  // CG iterations (implicit), local-global iterations
                                    // (projective) or constraint sweeps (xpbd)
  double solver_residual = 0.0;     // relative residual of the last linear solve
  bool solver_converged = true;     // false when a step's linear solve stopped at its cap
};

// What a solver's step reads, reports and works in, as Jolt's soft-body update context: the
// inputs (constant during a step), the report, and the scratch, which is sized once per model
// (allocate, again at each re-bake) and reused, so that a step allocates nothing.
//
// Forces are computed in two passes so that no two threads ever write the same particle and
// the sums do not depend on the thread count: each spring writes its own force (pass 1), then
// each particle adds up its springs in a fixed order, from a table built here (pass 2).
struct StepContext {
  StepInputs in;
  StepReport report;

  // Scratch: the last force evaluation, and the tables that sum it per particle.
  std::vector<double> fx, fy, fz;                       // N, total force on each particle
  std::vector<double> spring_fx, spring_fy, spring_fz;  // N, each spring's force on its end a
  std::vector<double> spring_length;                    // m, current length of each spring
  std::vector<double> spring_tension;  // N, elastic tension of each spring (> 0 stretched)
  // Springs of particle i: entries adjacency[offset[i] .. offset[i+1]), each 2*spring + (1 if
  // the particle is end b, which receives the opposite force), in increasing spring order.
  std::vector<std::int32_t> adjacency_offset, adjacency;
  // Bending elements the same way (ElementForces): hinges (4 particles) and angle springs (3).
  ElementForces hinge_forces, angle_forces;
  bool have_forces = false;  // the arrays above hold a valid evaluation

  void allocate(const Model& model);
};

// The knobs of the solvers that iterate, from [simulation]; each solver keeps those it uses
// when it is made (make_solver).
struct SolverOptions {
  double cg_tolerance = 1e-6;     // implicit Euler: relative residual at which CG stops
  int cg_max_iterations = 500;    // implicit Euler: CG iteration cap per step
  int iterations = 1;             // xpbd: constraint iterations per step
  bool tethers = false;           // xpbd: long-range attachments to the kinematic particles
  bool double_precision = false;  // xpbd: double sweeps instead of float
  int pd_iterations = 10;         // projective: local-global iterations per step
  bool cholesky = false;          // implicit Euler: CG preconditioned by a factor of A

  static SolverOptions from(const SimulationSettings& simulation);
};

// Loops over at least this many items run on several threads; smaller ones are not worth it.
inline constexpr std::size_t kParallelGrain = 2048;

// Gravity, air drag, the springs (Hooke plus damping along the spring) and the bending hinges at
// the state's positions and velocities, into ctx.fx/fy/fz; also records each spring's length
// and tension.
void compute_forces(const Model& model, const State& state, StepContext& ctx);
// Gravity, drag and the spring and bending forces already in ctx.spring_f* and ctx.*_forces,
// summed per particle in the fixed adjacency order (the second force pass, for solvers that
// compute spring forces themselves).
void gather_forces(const Model& model, const State& state, StepContext& ctx);

// Restrict-qualified views of the arrays an explicit integrator updates: they never overlap,
// which lets its per-particle loop vectorise.
struct ParticleViews {
  double* __restrict x, * __restrict y, * __restrict z;
  double* __restrict vx, * __restrict vy, * __restrict vz;
  const double* __restrict fx, * __restrict fy, * __restrict fz;
  const double* __restrict inv_mass;
  std::ptrdiff_t count;

  ParticleViews(State& s, const StepContext& ctx)
      : x(s.x.data()),
        y(s.y.data()),
        z(s.z.data()),
        vx(s.vx.data()),
        vy(s.vy.data()),
        vz(s.vz.data()),
        fx(ctx.fx.data()),
        fy(ctx.fy.data()),
        fz(ctx.fz.data()),
        inv_mass(s.inv_mass.data()),
        count(std::ptrdiff_t(s.x.size())) {}
};

class Solver {
 public:
  virtual ~Solver() = default;
  // Called after ctx.allocate(model), at the start and at each re-bake (a tear, a pin edit):
  // bake solver-specific tables and scratch.
  virtual void prepare(const Model& model, const Kinematics& kinematics, StepContext& ctx) {
    (void)model;
    (void)kinematics;
    (void)ctx;
  }
  virtual void advance(const Model& model, State& state, StepContext& ctx) = 0;
  // What the solver carries from one step to the next beyond the state and the context's forces
  // (none for most), for checkpoints; load runs after prepare.
  virtual void save(detail::BinaryWriter& out) const { (void)out; }
  virtual void load(detail::BinaryReader& in) { (void)in; }
  // Fills ctx.f*, spring_length and spring_tension for the current state (pin reactions, when
  // the last step left none). Force-based solvers evaluate the springs; XPBD reports its
  // constraint forces, which also covers inextensible (zero-compliance) constraints.
  virtual void evaluate_forces(const Model& model, const State& state, StepContext& ctx) {
    compute_forces(model, state, ctx);
  }
};

// One solver of the list: what it is, how to make one, and its rule for `substeps = "auto"`.
struct SolverEntry {
  SolverTraits traits;
  std::unique_ptr<Solver> (*make)(const SolverOptions& options);
  int (*substeps)(const Settings& settings, const Model& model);  // solvers/step_choice.h
};

// The one list of solvers; adding a solver adds a line to it (solvers/registry.cpp).
std::span<const SolverEntry> solver_registry();
// The entry named `name`; throws Error(kInput) for an unknown name.
const SolverEntry& solver_entry(std::string_view name);
std::unique_ptr<Solver> make_solver(std::string_view name, const SolverOptions& options = {});

}  // namespace drape
