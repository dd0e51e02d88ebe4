// Fuzzes the OBJ reader, then the collider mesh check on whatever parses (as the scene loader
// does for a `type = "mesh"` collider). Only drape::Error may come out.
#include <drape/error.h>

#include "collision/mesh_check.h"
#include "io/obj_reader.h"

#include <cstddef>
#include <cstdint>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const drape::detail::TriangleMesh mesh = drape::detail::parse_obj(text, "fuzz.obj");
    drape::detail::check_closed_mesh(mesh.positions, mesh.triangles, "fuzz.obj");
  } catch (const drape::Error&) {
  }
  return 0;
}
