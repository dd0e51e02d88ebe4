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
  // The signed volume (the sum of the tetrahedra the triangles span with a point) is positive
  // when the faces wind counter-clockwise seen from outside, so that their normals point out.
  // An inside-out mesh would have every point of space "inside" it. (The whole mesh's, not each
  // piece's: a hollow solid's inner surface rightly faces inward.)
  const Vec3 origin = vertices[std::size_t(triangles[0])];
  double volume = 0.0;
  for (std::size_t t = 0; t < nt; ++t) {
    const std::int32_t* v = &triangles[3 * t];
    const Vec3 a = vertices[std::size_t(v[0])] - origin, b = vertices[std::size_t(v[1])] - origin,
               c = vertices[std::size_t(v[2])] - origin;
    volume += a.dot(b.cross(c)) / 6.0;
  }
  if (volume < 0.0)
    throw Error(ErrorKind::kInput,
                fmt::format("{}: the faces are wound inward (signed volume {:.3g} m^3 < 0: the "
                            "normals point into the solid, so every point around it would count "
                            "as inside); reverse the vertex order of every face, e.g. `f 1 2 3` "
                            "-> `f 1 3 2`, or recalculate the normals outside in a modelling tool",
                            who, volume));
}

}  // namespace drape::detail
