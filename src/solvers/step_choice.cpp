// The step each solver picks for `substeps = "auto"` (the default). One function per rule, so
// that a solver's rule can be tuned here without touching the solver.
#include "solvers/step_choice.h"

#include "solvers/solver.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace drape {

namespace {

constexpr int kMostSubsteps = 100000;  // per frame: beyond this a scene is not worth running

// A Gershgorin bound, per particle, on the rows of M^-1 K (the springs, bending as k / l^2 on
// the shortest rest edge): the largest eigenvalue of M^-1 K, omega_max^2, is at most
// max_i 2 sum_e k_e / m_i. And the springs' smallest damping over stiffness c / k: the
// damping rate over omega^2 of the stiffest (structural) mode.
struct RowBounds {
  double omega2 = 0.0;         // 1/s^2, bound on omega_max^2
  double damping_ratio = 1e9;  // s, min over springs of c / k (explicit Euler)
};

RowBounds row_bounds(const Model& m) {
  const std::size_t n = m.particle_count;
  std::vector<double> k(n, 0.0);
  double shortest = 1e300, ratio = 1e9;
  for (std::size_t e = 0; e < m.springs.size(); ++e) {
    if (!std::isfinite(m.springs.stiffness[e])) continue;  // a constraint (xpbd only)
    for (const std::int32_t p : {m.springs.a[e], m.springs.b[e]})
      k[std::size_t(p)] += m.springs.stiffness[e];
    if (m.springs.damping[e] > 0.0 && m.springs.stiffness[e] > 0.0)
      ratio = std::min(ratio, m.springs.damping[e] / m.springs.stiffness[e]);
    shortest = std::min(shortest, m.springs.rest[e]);
  }
  const double l2 = shortest < 1e300 ? shortest * shortest : 1.0;
  // A turning angle moves by about 1 / l per metre at each vertex (twice at the middle one).
  for (std::size_t j = 0; j < m.angles.size(); ++j)
    for (const std::int32_t p : {m.angles.a[j], m.angles.b[j], m.angles.c[j]})
      k[std::size_t(p)] += 4.0 * m.angles.stiffness[j] / l2;
  for (std::size_t j = 0; j < m.hinges.size(); ++j)
    for (const std::int32_t p : {m.hinges.a[j], m.hinges.b[j], m.hinges.c[j], m.hinges.d[j]})
      k[std::size_t(p)] += 4.0 * m.hinges.stiffness[j] / l2;
  RowBounds r;
  for (std::size_t i = 0; i < n; ++i) r.omega2 = std::max(r.omega2, 2.0 * k[i] / m.mass[i]);
  r.damping_ratio = ratio;
  return r;
}

int steps_for(double frame, double dt) {
  return int(std::clamp(std::ceil(frame / dt), 1.0, double(kMostSubsteps)));
}

}  // namespace

// Symplectic Euler and velocity Verlet are stable for dt < 2 / omega_max (the leapfrog
// bound); the Gershgorin bound is above omega_max, and 0.9 leaves room for damping and for
// springs stretched past their rest stiffness by contact.
int explicit_substeps(const Settings& s, const Model& m) {
  const RowBounds r = row_bounds(m);
  return steps_for(1.0 / s.simulation.fps, 0.9 * 2.0 / std::sqrt(std::max(r.omega2, 1e-12)));
}

// Forward Euler gains energy in every undamped mode: |1 + lambda dt| < 1 for the damped
// oscillator's lambda = -zeta omega + i omega needs dt < 2 zeta / omega = lambda_max(M^-1 C) /
// lambda_max(M^-1 K), which for the stiffest mode is about its springs' c / k.
// Undamped cloth gets twenty times the leapfrog step count and still gains energy slowly.
int forward_euler_substeps(const Settings& s, const Model& m) {
  const RowBounds r = row_bounds(m);
  const double leapfrog = 0.9 * 2.0 / std::sqrt(std::max(r.omega2, 1e-12));
  const double dt =
      r.damping_ratio < 1e9 ? std::min(leapfrog, 0.9 * r.damping_ratio) : leapfrog / 20.0;
  return steps_for(1.0 / s.simulation.fps, dt);
}

// XPBD is stable at any step; its accuracy is how far a correction travels. A Gauss-Seidel
// sweep carries one about an edge, so a frame takes about one sweep per edge across the sheet
// (the longer grid side, or sqrt of the particles of a mesh) to hold the strain near 2 %
// (bench/results/peer-dev-2core.md: 60 substeps at 70^2), with at least 10 steps a frame.
int xpbd_substeps(const Settings& s, const Model& m) {
  const double across = s.cloth.is_grid() ? double(std::max(s.cloth.nu, s.cloth.nv) - 1)
                                          : std::sqrt(double(m.particle_count));
  const double sweeps = std::max(10.0, across) / std::max(1, s.simulation.iterations);
  return int(std::clamp(std::ceil(sweeps), 10.0, double(kMostSubsteps)));
}

namespace {

// Self-collision keeps two layers self_thickness apart by a pass after each step; a step that
// moves the cloth much further than that lets layers pass through before the pass sees them.
// With collision.self on, a step moves at most self_thickness at `speed` (m/s).
int self_collision_substeps(const Settings& s, double speed) {
  if (!s.collision.self) return 1;
  return steps_for(1.0 / s.simulation.fps, s.collision.self_thickness / speed);
}

}  // namespace

// Backward Euler is stable at any step and its friction is exact at one (the incline within
// 1 %); two steps a frame keep a landing's contact within a step of where it happens and
// halve its numerical damping at 60 Hz. Below 30 fps, steps of at most 1/60 s. With
// self-collision, steps that move 1 m/s cloth at most its thickness: `fold` at 30^2 and 50^2
// and `drape` at 30^2 keep 0 crossing pairs over 90 frames (5 steps a frame at 4 mm), where 2
// left 97.
int implicit_substeps(const Settings& s, const Model&) {
  return std::max(
      {2, steps_for(1.0 / s.simulation.fps, 1.0 / 60.0), self_collision_substeps(s, 1.0)});
}

// Projective: backward Euler's rule, but its iterate, stopped after pd_iterations, moves layers
// further than the step's solution, so with self-collision the step is for 4 m/s: 17 steps a
// frame at 4 mm keep `fold` 50^2 and `drape` 30^2 and 70^2 at 0 crossing pairs over 90 frames
// (5 left 1 066, 10 left 20 on `drape` 30^2).
int projective_substeps(const Settings& s, const Model& m) {
  return std::max(implicit_substeps(s, m), self_collision_substeps(s, 4.0));
}

int choose_substeps(const Settings& settings, const Model& model) {
  return solver_entry(settings.simulation.solver).substeps(settings, model);
}

}  // namespace drape
