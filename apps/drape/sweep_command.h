// `drape sweep` (apps/drape/sweep_command.cpp): the Python sweep runner, drape.sweep.
#pragma once

#include <CLI/CLI.hpp>

namespace drape::cli {

// Adds `sweep` to `parent` (command.h): every argument after it, --help too, goes to
// `DRAPE_PYTHON_EXECUTABLE -m drape.sweep ARGS...`.
void add_sweep_command(CLI::App& parent);

}  // namespace drape::cli
