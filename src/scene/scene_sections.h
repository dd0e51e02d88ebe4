// The scene reader's parts shared between its files: scene.cpp reads the file and its sections,
// scene_colliders.cpp the [[collider]] tables, scene_output.cpp the [output] table.
#pragma once

#include <drape/settings.h>

#include "io/toml_reader.h"

#include <string>
#include <vector>

namespace drape::detail {

// The most frames a run may have (simulation.duration x simulation.fps): 46 hours at 60 fps,
// and far from int's limit. More is refused at load, naming the key.
inline constexpr int kMaxFrames = 10'000'000;

// The table [key] of the scene, or an empty one.
const toml::table& section_table(const toml::table& root, const std::string& key,
                                 const std::string& source);

// Refuses, at cloth.grid, a grid whose estimated memory passes what the machine allows
// (scene_memory.cpp).
void check_grid_memory(const toml::table& root, const Settings& s);

// [[name]] arrays of tables; a single [name] table is accepted as an array of one.
std::vector<const toml::table*> table_array(const toml::table& root, const std::string& key,
                                            const std::string& source);

// Fails on `key` unless the asset at `path` (a mesh) can be read.
void check_readable_asset(TableReader& r, const std::string& key, const std::string& path,
                          const Settings& s);

// One [[collider]] table, validated; a mesh collider's mesh is parsed and checked closed, and a
// sphere given by a mesh gets its fitted centre and radius.
ColliderSettings read_collider(const toml::table& t, const std::string& section, const Settings& s);

// The [output] table (scene_output.cpp): folder, OBJ frames and the cache formats.
void read_output(const toml::table& t, const std::string& source, OutputSettings& o);

}  // namespace drape::detail
