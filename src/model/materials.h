// Built-in material presets that `[cloth] material = "NAME"` starts from.
#pragma once

#include <drape/settings.h>

#include <string>
#include <vector>

namespace drape::detail {

const MaterialSettings* find_material(const std::string& name);
std::vector<std::string> material_names();

}  // namespace drape::detail
