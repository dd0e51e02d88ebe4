// The pieces of the model bake that the grid bake (grid.cpp) shares with model.cpp, which bakes
// mesh cloths, masses and pins, and explains the stiffness mapping at its top.
#pragma once

#include <drape/model.h>
#include <drape/settings.h>

#include <cstddef>
#include <cstdint>

namespace drape::detail {

// Appends the spring a-b at its rest length with k = modulus * share and c = viscosity * share:
// share is w / l, the width of the strip it stands for over its rest length.
void add_spring(Model& m, std::int32_t a, std::int32_t b, double share, SpringKind kind,
                double modulus, double viscosity);

// n particles, every per-particle array zero.
void resize_particles(Model& m, std::size_t n);

// A grid cloth: its particles, lumped areas, springs, angle springs, triangles and hinges.
void build_grid(const Settings& s, Model& m);

}  // namespace drape::detail
