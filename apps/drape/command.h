// What the commands share (apps/drape/command.cpp): how each runs once parsed, the exit status
// of an error, and the --set overrides. Every command's file offers one registration function,
// add_X_command(CLI::App& parent), that creates its subcommand on `parent`, owns its options
// (held by the subcommand's callback) and runs the command through run_on_parse; main.cpp is
// the list of those functions.
#pragma once

#include <drape/error.h>
#include <drape/scene.h>

#include <CLI/CLI.hpp>
#include <functional>
#include <string>
#include <vector>

namespace drape::cli {

// Makes `command` the callback of `sub`: CLI11 calls it from CLI::App::parse once everything
// is parsed and checked. A non-zero exit status leaves parse as CLI::RuntimeError(status),
// which main returns; an error the command does not handle itself (drape::Error) leaves parse
// as it is, for main to print.
void run_on_parse(CLI::App& sub, std::function<int()> command);

// The exit status of an error: 2 bad input, 3 input/output, 4 blow-up.
int exit_code(ErrorKind kind);
std::vector<Override> parse_overrides(const std::vector<std::string>& sets);

// A check for an integer option: at least `least` ("must be at least 1, not 0"), instead of
// CLI11's ranges, whose messages print the largest double in full.
CLI::Validator at_least(long long least);
// A check for a real-valued option: a finite number from `least` to `most` ("must be a number
// from 0 to 1000, not nan"); CLI11's Range lets NaN through (no comparison with it is false).
CLI::Validator finite_range(double least, double most);
// A check for a folder option: its name is not empty.
CLI::Validator folder_name();

}  // namespace drape::cli
