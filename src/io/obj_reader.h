// Reading triangle meshes from OBJ text with tinyobjloader.
#pragma once

#include <drape/settings.h>

#include <cstdint>
#include <string>
#include <vector>

namespace drape::detail {

struct TriangleMesh {
  std::vector<Vec3> positions;          // m (as written in the file)
  std::vector<double> u, v;             // per position, from the first vt seen, else 0
  std::vector<std::int32_t> triangles;  // 3 indices per triangle (polygons are fanned)
};

// Parses OBJ text; `who` names the file in messages. Throws Error(kInput) for a mesh that
// tinyobjloader rejects or that has no vertices.
TriangleMesh parse_obj(const std::string& text, const std::string& who);

}  // namespace drape::detail
