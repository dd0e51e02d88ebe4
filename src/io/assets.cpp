// Assets named by a scene (meshes): a file beside the scene, or one compiled into the binary.
#include <drape/error.h>

#include "io/assets.h"

#include <fmt/format.h>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace drape::detail {

namespace {

namespace fs = std::filesystem;

// A scene's asset: the built-in one (its bytes), or the file's path.
struct Asset {
  const EmbeddedAsset* embedded = nullptr;
  fs::path file;
};

// Throws Error(kInput) for a missing asset, naming `who` for a built-in one.
Asset find_asset(const std::string& base_dir, const std::string& relative_path,
                 const std::string& who) {
  if (base_dir.empty() && !fs::path(relative_path).is_absolute()) {
    const std::string normal = fs::path(relative_path).lexically_normal().generic_string();
    if (const auto* asset = find_embedded_asset(normal)) return Asset{asset, {}};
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
  return Asset{nullptr, p};
}

std::string_view embedded_text(const EmbeddedAsset& asset) {
  return std::string_view(reinterpret_cast<const char*>(asset.data), asset.size);
}

}  // namespace

std::string read_asset(const std::string& base_dir, const std::string& relative_path,
                       const std::string& who) {
  const Asset asset = find_asset(base_dir, relative_path, who);
  if (asset.embedded) return std::string(embedded_text(*asset.embedded));
  std::ifstream in(asset.file, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  if (!in)
    throw Error(ErrorKind::kInput, fmt::format("cannot read mesh file '{}'", asset.file.string()));
  return text.str();
}

void check_asset(const std::string& base_dir, const std::string& relative_path,
                 const std::string& who) {
  const Asset asset = find_asset(base_dir, relative_path, who);
  if (!asset.embedded && !std::ifstream(asset.file, std::ios::binary))
    throw Error(ErrorKind::kInput, fmt::format("cannot read mesh file '{}'", asset.file.string()));
}

void hash_asset(const std::string& base_dir, const std::string& relative_path,
                const std::string& who, std::uint64_t& h) {
  const auto fold = [&h](const char* bytes, std::size_t n) {
    for (std::size_t i = 0; i < n; ++i) h = (h ^ std::uint8_t(bytes[i])) * 1099511628211ull;
  };
  const Asset asset = find_asset(base_dir, relative_path, who);
  if (asset.embedded) {
    fold(reinterpret_cast<const char*>(asset.embedded->data), asset.embedded->size);
    return;
  }
  std::error_code ec;
  const std::uintmax_t size = fs::file_size(asset.file, ec);
  if (ec || size > kMaxObjBytes) {
    const std::string text = fmt::format("size {}", ec ? 0 : size);
    fold(text.data(), text.size());
    return;
  }
  std::ifstream in(asset.file, std::ios::binary);
  char chunk[1 << 16];
  while (in.read(chunk, sizeof chunk) || in.gcount() > 0) fold(chunk, std::size_t(in.gcount()));
}

TriangleMesh read_obj_asset(const std::string& base_dir, const std::string& relative_path,
                            const std::string& who) {
  const Asset asset = find_asset(base_dir, relative_path, who);
  if (asset.embedded) return parse_obj(embedded_text(*asset.embedded), relative_path);
  try {
    return read_obj_file(asset.file.string(), relative_path);
  } catch (const Error& e) {  // a scene's mesh that cannot be read is bad input, as above
    if (e.kind() != ErrorKind::kIo) throw;
    throw Error(ErrorKind::kInput, e.what());
  }
}

}  // namespace drape::detail
