// `drape bench`: times the step loop, or compares the solvers' accuracy
// (apps/drape/bench_command.cpp).
#pragma once

#include <drape/drape.h>

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

namespace drape::cli {

struct BenchOptions {
  std::string scene = "report";  // the report's model, as bench/results/ were recorded
  int grid = 70;
  std::string solver;
  int frames = 30;
  int repeats = 3;
  int threads = 0;
  int substeps = 0;  // 0: the scene's, scaled with the grid
  bool compare = false;
  bool scaling = false;                  // --scaling: the peer scene at each of `grids`
  std::vector<int> grids{64, 128, 256};  // --grids, for --scaling
  std::vector<std::string> sets;         // --set overrides, applied after the options above
};
// Adds `bench` and its options to `parent` (command.h).
void add_bench_command(CLI::App& parent);
// `--scaling` (apps/drape/bench_scaling.cpp).
int bench_scaling(const BenchOptions& o);

}  // namespace drape::cli
