// Library materials are TOML files with the same keys as a scene's [material] section, so a
// scene override and a library entry mean the same thing. They are compiled into the binary
// (cmake/embed_assets.cmake) and parsed when asked for; an entry that does not parse is a bug
// in the shipped files, and a test loads every one.
#include "scene/material_library.h"

#include <drape/error.h>
#include <drape/scene.h>

#include "io/assets.h"

#include <fmt/format.h>

namespace drape {

namespace {

constexpr std::string_view kPrefix = "materials/";

MaterialSettings parse_material(const detail::EmbeddedAsset& asset) {
  const std::string_view path(asset.path);
  const std::string name(path.substr(kPrefix.size(), path.size() - kPrefix.size() - 5));
  const std::string source = fmt::format("<built-in {}>", path);
  toml::table root;
  try {
    root = toml::parse(std::string_view(reinterpret_cast<const char*>(asset.data), asset.size),
                       source);
  } catch (const toml::parse_error& e) {
    throw Error(ErrorKind::kInput, fmt::format("{}:{}:{}: {}", source, e.source().begin.line,
                                               e.source().begin.column, e.description()));
  }
  MaterialSettings m;
  m.name = name;
  detail::TableReader r(root, "", source);
  read_material_fields(r, m);
  r.finish();
  return m;
}

}  // namespace

std::vector<MaterialSettings> material_library() {
  std::vector<MaterialSettings> out;
  MaterialSettings defaults;
  defaults.description = "drape's defaults: a light, soft cotton-like sheet";
  defaults.source = "not measured; order-of-magnitude values";
  out.push_back(defaults);
  for (auto* a = detail::embedded_assets_begin(); a != detail::embedded_assets_end(); ++a) {
    const std::string_view path(a->path);
    // Subfolders (materials/validation/: published drape sets) hold other files, not materials.
    if (path.starts_with(kPrefix) && path.ends_with(".toml") &&
        path.find('/', kPrefix.size()) == std::string_view::npos)
      out.push_back(parse_material(*a));
  }
  return out;
}

}  // namespace drape

namespace drape::detail {

std::vector<std::string> material_names() {
  std::vector<std::string> names;
  for (const MaterialSettings& m : material_library()) names.push_back(m.name);
  return names;
}

MaterialSettings find_material(const std::string& name) {
  for (MaterialSettings& m : material_library())
    if (m.name == name) return m;
  throw Error(ErrorKind::kInput, fmt::format("no material '{}' in the library", name));
}

}  // namespace drape::detail
