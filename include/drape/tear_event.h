// TearEvent in a header of its own, so that the tearing code (src/tearing), which the simulation
// uses, can name it without including the simulation.
#pragma once

#include <drape/settings.h>

#include <cstdint>

namespace drape {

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
