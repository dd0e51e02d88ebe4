// `drape info` (apps/drape/info_command.cpp): what a scene makes, without running it.
#pragma once

#include <CLI/CLI.hpp>

namespace drape::cli {

// Adds `info` and its options to `parent` (command.h).
void add_info_command(CLI::App& parent);

}  // namespace drape::cli
