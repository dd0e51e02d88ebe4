// `drape materials` (apps/drape/materials_command.cpp): the material library as a table.
#pragma once

#include <CLI/CLI.hpp>

namespace drape::cli {

// Adds `materials` to `parent` (command.h).
void add_materials_command(CLI::App& parent);

}  // namespace drape::cli
