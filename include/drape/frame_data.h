// What a run records of each frame: its statistics (stats.csv), the holders' reactions
// (reactions.csv) and the edges torn (tears.csv). Plain data, in a header of its own so that
// the writers (output.h) and the tearing code can name it without the simulation.
#pragma once

#include <drape/settings.h>

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace drape {

// What stats.csv records for one frame. Energies in joules.
struct FrameStats {
  int frame = 0;
  double time = 0.0;        // s
  double kinetic = 0.0;     // J, sum 1/2 m v^2 over free particles
  double potential = 0.0;   // J, gravitational, -sum m g.x (zero at the origin)
  double elastic = 0.0;     // J, 1/2 k (L - l)^2 over unbroken springs + bending hinges
  double total = 0.0;       // J
  double max_strain = 0.0;  // max (L - l)/l over unbroken structural springs
  std::size_t broken_springs = 0;
  std::size_t pieces = 1;                 // connected pieces of cloth
  std::size_t collider_penetrations = 0;  // free particles inside a collider's surface
  std::size_t self_intersections = 0;     // pairs of the cloth's triangles that intersect
  long long solver_iterations = 0;  // implicit-euler: CG iterations in the frame; xpbd: sweeps
  double solver_residual = 0.0;     // implicit-euler: relative CG residual of the last step
  // implicit-euler: every step of the frame reached cg_tolerance (false: CG stopped at
  // cg_max_iterations in at least one); true for the solvers that do not iterate to a tolerance.
  bool solver_converged = true;
  double step_ms = 0.0;  // wall time of the frame's steps
};

// The force (N) that each holder of the cloth exerts on it, averaged over the last frame
// (Simulation::reactions; reactions.csv). names[k] labels force[k]: "pin<k>" for the scene's
// [[pin]] tables, "motion<k>" for its [[motion]] tables, "<shape><k>" for its colliders,
// "held" for particles held otherwise (the viewer's pins and grab, a torn pin's copies) and
// "free" for the rest of the cloth (what the forces do not explain there: ~0 at rest).
struct Reactions {
  std::vector<std::string> names;
  std::vector<Vec3> force;
};

// One edge torn (or cut), as tears.csv records it.
struct TearEvent {
  double time = 0.0;                      // s, end of the step in which it tore
  int frame = 0;                          // the frame being computed (1 = the first)
  std::int32_t a = 0, b = 0;              // the edge's particles, in the original numbering
  Vec3 position{0.0, 0.0, 0.0};           // m, the edge's midpoint when it tore
  double load = 0.0;                      // N/m, tension across the edge (0 for a cut)
  double force = 0.0;                     // N, load times the edge's rest length
  std::int32_t piece_a = 0, piece_b = 0;  // the piece each side is in after the split
};

}  // namespace drape
