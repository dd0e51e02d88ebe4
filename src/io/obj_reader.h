// Reading triangle meshes from OBJ text with tinyobjloader. A file is streamed: one chunk and
// one line in memory besides the mesh, and what cannot be OBJ text is refused at its first
// line (a NUL byte, a line past kMaxObjLine), before the whole file is read.
#pragma once

#include <drape/settings.h>

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace drape::detail {

struct TriangleMesh {
  std::vector<Vec3> positions;          // m (as written in the file)
  std::vector<double> u, v;             // per position, from the first vt seen, else 0
  std::vector<std::int32_t> triangles;  // 3 indices per triangle (polygons are fanned)
  std::vector<float> texcoords;         // every vt line's u and v, in the file's order
};

// The largest OBJ read (bytes): some ten million vertices and their faces, far past what a
// cloth or a collider needs; a larger file (a disk image) is refused before a byte is read.
inline constexpr std::uintmax_t kMaxObjBytes = std::uintmax_t(1) << 30;
// The longest line (bytes); OBJ text is lines of a few words.
inline constexpr std::size_t kMaxObjLine = std::size_t(1) << 20;
// A file with no vertex in this many bytes from its start is refused there.
inline constexpr std::uintmax_t kObjVertexWithin = std::uintmax_t(64) << 20;

// Parses OBJ text held in memory (a built-in asset); `who` names it in messages. Throws
// Error(kInput) for a mesh that tinyobjloader rejects, that has no vertices, or that is not
// OBJ text (the limits above), naming `who` and the line.
TriangleMesh parse_obj(std::string_view text, const std::string& who);
// The same for the file at `path`, streamed. Throws Error(kIo) when it cannot be read.
TriangleMesh read_obj_file(const std::string& path, const std::string& who);

}  // namespace drape::detail
