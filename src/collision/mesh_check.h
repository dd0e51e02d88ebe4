// The checks a collider mesh must pass, on their own so that the scene loader can refuse a bad
// mesh with its line without building the collider (and its tree) only to throw it away.
#pragma once

#include <drape/settings.h>

#include <cstdint>
#include <string>
#include <vector>

namespace drape::detail {

// Throws Error(kInput), naming `who`, unless the mesh has at least 4 triangles, none of zero
// area, is closed (every edge in exactly two triangles) and is wound outward (a positive
// signed volume: the faces counter-clockwise seen from outside).
void check_closed_mesh(const std::vector<Vec3>& vertices,
                       const std::vector<std::int32_t>& triangles, const std::string& who);

}  // namespace drape::detail
