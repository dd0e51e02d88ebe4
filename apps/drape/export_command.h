// Animation caches from the command line: `drape run --format pc2,glb` (through
// [output] formats) and `drape export RUN_DIR --format glb`, which converts a finished run
// folder's OBJ frames without simulating again (apps/drape/export_command.cpp).
#pragma once

#include <drape/cache.h>

#include <CLI/CLI.hpp>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace drape::cli {

// The run's caches ([output] formats besides obj) with their colliders, or null when none.
struct RunCaches {
  CacheWriter writer;
  CacheColliders colliders;
  RunCaches(const Settings& settings, const std::filesystem::path& dir, double half_size);
};
std::unique_ptr<RunCaches> make_run_caches(const Settings& settings,
                                           const std::filesystem::path& dir,
                                           double ground_half_size);
// Refuses (Error(kInput), at output.formats) a .glb over its 4 GiB limit before a run starts.
void check_cache_sizes(const Settings& settings, std::size_t particles, int frames);

// Adds `export` and its options to `parent` (command.h).
void add_export_command(CLI::App& parent);

}  // namespace drape::cli
