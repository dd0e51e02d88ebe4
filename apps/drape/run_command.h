// `drape run`: a scene run to OBJ frames, stats.csv and tears.csv, with checkpoints, and
// `drape run --resume DIR`, which continues a killed run (apps/drape/run_command.cpp).
#pragma once

#include <drape/error.h>
#include <drape/scene.h>

#include <string>
#include <vector>

namespace drape::cli {

struct RunOptions {
  std::string scene = kDefaultScene;
  std::string out;
  int frames = 0;
  std::vector<std::string> sets;
  bool force = false;
  bool quiet = false;
  bool render = false;        // every written frame as a picture, and a video
  int checkpoint_every = 30;  // frames between checkpoints, 0 = none
  std::string resume;         // a run folder to continue
  std::string formats;        // --format: "obj,pc2,glb" (becomes --set output.formats=...)
};
int run(const RunOptions& o);

// The exit status of an error: 2 bad input, 3 input/output, 4 blow-up.
int exit_code(ErrorKind kind);
std::vector<Override> parse_overrides(const std::vector<std::string>& sets);

}  // namespace drape::cli
