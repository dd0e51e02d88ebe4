// Assets named by a scene (meshes): a file beside the scene, or one compiled into the binary.
#include <drape/error.h>

#include "io/assets.h"

#include <fmt/format.h>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace drape::detail {

std::string read_asset(const std::string& base_dir, const std::string& relative_path,
                       const std::string& who) {
  namespace fs = std::filesystem;
  if (base_dir.empty() && !fs::path(relative_path).is_absolute()) {
    const std::string normal = fs::path(relative_path).lexically_normal().generic_string();
    if (const auto* asset = find_embedded_asset(normal))
      return std::string(reinterpret_cast<const char*>(asset->data), asset->size);
    throw Error(ErrorKind::kInput,
                fmt::format("{}: no built-in asset '{}' (built-in scenes can only use the meshes "
                            "under scenes/ and assets/)",
                            who, relative_path));
  }
  const fs::path p = fs::path(relative_path).is_absolute() ? fs::path(relative_path)
                                                           : fs::path(base_dir) / relative_path;
  std::error_code ec;
  if (!fs::is_regular_file(p, ec))
    throw Error(ErrorKind::kInput, fmt::format("mesh file '{}' not found", p.string()));
  std::ifstream in(p, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  if (!in) throw Error(ErrorKind::kInput, fmt::format("cannot read mesh file '{}'", p.string()));
  return text.str();
}

}  // namespace drape::detail
