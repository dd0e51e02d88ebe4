// `drape materials` and `drape lab cantilever|drape` (apps/drape/lab_commands.cpp).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace drape::cli {

int list_materials();

// Makes `dir` ready for outputs: created if missing; if not empty, refused unless `force`, and
// then only drape's own files in it are removed (main.cpp).
void prepare_output(const std::filesystem::path& dir, bool force);
// Makes `dir` (a run folder's render/) ready for pictures: created if missing, and drape's own
// frame_NNNN.png in it removed; nothing else is touched.
void prepare_pictures(const std::filesystem::path& dir);

struct CantileverOptions {
  std::string material;
  std::string direction = "warp";
  int segments = 40;
  std::vector<std::string> sets;
};
int lab_cantilever(const CantileverOptions& o);

struct DrapeOptions {
  std::string material;
  double edge = 0.0075;  // m, mesh spacing
  std::string out;
  bool force = false;
  std::vector<std::string> sets;
};
int lab_drape(const DrapeOptions& o);

}  // namespace drape::cli
