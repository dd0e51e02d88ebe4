// `drape view`: the interactive viewer (apps/drape/viewer/viewer.cpp), which
// view_command.cpp registers.
#pragma once

#include <string>
#include <vector>

namespace drape::cli {

struct ViewOptions {
  std::string scene = "drape";
  std::vector<std::string> sets;
  int frames = 0;          // > 0: run this many frames, then exit
  std::string screenshot;  // PNG of the window at exit
  std::string script;      // timed inputs (docs/viewer.md)
  int width = 1280, height = 800;
};
int view(const ViewOptions& o);

}  // namespace drape::cli
