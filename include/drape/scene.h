// Scene files (TOML) to validated Settings. See docs/scenes.md for every key.
#pragma once

#include <drape/settings.h>

#include <string>
#include <string_view>
#include <vector>

namespace drape {

// One `--set key.path=value` override: the value is read as TOML, or as a string if it is not
// valid TOML (so `--set simulation.solver=verlet` works without quotes).
struct Override {
  std::string path;   // "simulation.substeps", "collider.0.friction"
  std::string value;  // "40"
};

// Parses "key.path=value"; throws Error(kInput) when there is no '=' or no key.
Override parse_override(std::string_view text);

// Loads a scene from a file path, or from a built-in name when no such file exists.
// Throws Error(kInput) naming file, line, column and key for any problem.
Settings load_scene(const std::string& path_or_name, const std::vector<Override>& overrides = {});

// Loads a scene from TOML text. `source` names it in messages; `base_dir` resolves meshes
// ("" means the built-in assets).
Settings load_scene_text(std::string_view toml_text, const std::string& source,
                         const std::string& name, const std::string& base_dir,
                         const std::vector<Override>& overrides = {});

struct BuiltinScene {
  std::string name;
  std::string description;
};
std::vector<BuiltinScene> builtin_scenes();
inline constexpr const char* kDefaultScene = "drape";

// The material library: "default" (the settings' defaults) and every materials/NAME.toml
// compiled into the binary, in name order. `[cloth] material = "NAME"` starts from one.
std::vector<MaterialSettings> material_library();

// A collider's shape in one line, as `drape info` prints it: "sphere centre (0, 0.3, 0) radius
// 0.3 m".
std::string collider_summary(const ColliderSettings& collider);

}  // namespace drape
