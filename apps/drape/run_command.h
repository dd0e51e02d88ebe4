// `drape run`: a scene run to OBJ frames, stats.csv and tears.csv, with checkpoints, and
// `drape run --resume DIR`, which continues a killed run (apps/drape/run_command.cpp).
#pragma once

#include <CLI/CLI.hpp>

namespace drape::cli {

// Adds `run` and its options to `parent` (command.h).
void add_run_command(CLI::App& parent);

}  // namespace drape::cli
