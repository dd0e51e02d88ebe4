// `drape scenes` (apps/drape/scenes_command.cpp): the built-in scenes, one a line.
#pragma once

#include <CLI/CLI.hpp>

namespace drape::cli {

// Adds `scenes` to `parent` (command.h).
void add_scenes_command(CLI::App& parent);

}  // namespace drape::cli
