#include "collision/mesh_check.h"

#include <drape/error.h>

#include <fmt/format.h>
#include <algorithm>
#include <map>

namespace drape::detail {

void check_closed_mesh(const std::vector<Vec3>& vertices,
                       const std::vector<std::int32_t>& triangles, const std::string& who) {
  const std::size_t nt = triangles.size() / 3;
  if (nt < 4)
    throw Error(ErrorKind::kInput,
                fmt::format("{}: a collider mesh needs at least 4 triangles (has {})", who, nt));
  std::map<std::pair<std::int32_t, std::int32_t>, int> edges;  // edge -> triangles on it
  for (std::size_t t = 0; t < nt; ++t) {
    const std::int32_t* v = &triangles[3 * t];
    const Vec3 n = (vertices[v[1]] - vertices[v[0]]).cross(vertices[v[2]] - vertices[v[0]]);
    if (!(n.norm() > 0.0))
      throw Error(ErrorKind::kInput,
                  fmt::format("{}: triangle {} is degenerate (zero area)", who, t + 1));
    for (int k = 0; k < 3; ++k) {
      const std::int32_t i = v[k], j = v[(k + 1) % 3];
      ++edges[{std::min(i, j), std::max(i, j)}];
    }
  }
  for (const auto& [edge, sides] : edges)
    if (sides != 2)
      throw Error(ErrorKind::kInput,
                  fmt::format("{}: the mesh is not closed: edge {}-{} has {} triangle{} (a "
                              "collider mesh must be watertight, every edge in two triangles)",
                              who, edge.first + 1, edge.second + 1, sides, sides == 1 ? "" : "s"));
}

}  // namespace drape::detail
