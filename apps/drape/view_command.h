// `drape view` (apps/drape/view_command.cpp): the interactive viewer, apps/drape/viewer/.
#pragma once

#include <CLI/CLI.hpp>

namespace drape::cli {

// Adds `view` and its options to `parent` (command.h).
void add_view_command(CLI::App& parent);

}  // namespace drape::cli
