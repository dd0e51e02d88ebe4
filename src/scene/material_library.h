// The material library (materials/*.toml, compiled in) behind `[cloth] material = "NAME"`.
#pragma once

#include <drape/settings.h>

#include "io/toml_reader.h"

#include <string>
#include <vector>

namespace drape {

// Reads the [material] keys (see docs/scenes.md) into m; shared by scenes and library files.
void read_material_fields(detail::TableReader& r, MaterialSettings& m);

}  // namespace drape

namespace drape::detail {

std::vector<std::string> material_names();
// The library entry `name`; throws Error(kInput) when there is none.
MaterialSettings find_material(const std::string& name);

}  // namespace drape::detail
