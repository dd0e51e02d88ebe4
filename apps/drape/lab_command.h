// `drape lab cantilever|drape|validate`: the textile lab's standard fabric tests
// (apps/drape/lab_command.cpp; validate's own in validate_command.cpp).
#pragma once

#include <CLI/CLI.hpp>

namespace drape::cli {

// Adds `lab`, its three tests and their options to `parent` (command.h).
void add_lab_command(CLI::App& parent);

}  // namespace drape::cli
