#include "io/obj_reader.h"

#include <drape/error.h>

#include <fmt/format.h>
#include <tiny_obj_loader.h>
#include <sstream>

namespace drape::detail {

TriangleMesh parse_obj(const std::string& text, const std::string& who) {
  std::istringstream stream(text);
  tinyobj::attrib_t attrib;
  std::vector<tinyobj::shape_t> shapes;
  std::vector<tinyobj::material_t> materials;
  std::string warn, err;
  // No material reader: a cloth or collider mesh needs geometry only.
  const bool ok = tinyobj::LoadObj(&attrib, &shapes, &materials, &warn, &err, &stream, nullptr,
                                   /*triangulate=*/true);
  if (!ok || !err.empty())
    throw Error(ErrorKind::kInput, fmt::format("{}: not a valid OBJ mesh: {}", who, err));
  TriangleMesh mesh;
  const std::size_t n = attrib.vertices.size() / 3;
  if (n == 0) throw Error(ErrorKind::kInput, fmt::format("{}: the OBJ mesh has no vertices", who));
  mesh.positions.resize(n);
  for (std::size_t i = 0; i < n; ++i)
    mesh.positions[i] =
        Vec3(attrib.vertices[3 * i], attrib.vertices[3 * i + 1], attrib.vertices[3 * i + 2]);
  mesh.u.assign(n, 0.0);
  mesh.v.assign(n, 0.0);
  std::vector<bool> has_uv(n, false);
  for (const tinyobj::shape_t& shape : shapes) {
    for (const tinyobj::index_t& index : shape.mesh.indices) {
      if (index.vertex_index < 0 || std::size_t(index.vertex_index) >= n)
        throw Error(ErrorKind::kInput, fmt::format("{}: a face refers to a missing vertex", who));
      mesh.triangles.push_back(index.vertex_index);
      const std::size_t vi = std::size_t(index.vertex_index);
      if (index.texcoord_index >= 0 && !has_uv[vi]) {
        mesh.u[vi] = attrib.texcoords[2 * std::size_t(index.texcoord_index)];
        mesh.v[vi] = attrib.texcoords[2 * std::size_t(index.texcoord_index) + 1];
        has_uv[vi] = true;
      }
    }
  }
  return mesh;
}

}  // namespace drape::detail
