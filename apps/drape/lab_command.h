// `drape materials` and `drape lab cantilever|drape` (apps/drape/lab_command.cpp).
#pragma once

#include <drape/lab.h>

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace drape::cli {

int list_materials();

// The files a command writes into its output folder: the only ones --force replaces (with
// their ".part" temporaries), and the list its help and the README give. NNNN is a frame
// number, 4 digits or more (frame_file_name).
inline const std::vector<std::string> kRunOutputs = {
    "frame_NNNN.obj", "stats.csv",       "reactions.csv",
    "tears.csv",      "run.toml",        "preview.png",
    "checkpoint.bin", "video.mp4",       "render/frame_NNNN.png",
    "cloth.pc2",      "cloth.mdd",       "cloth.glb",
    "cloth.usda",     "cloth.spool.part"};
inline const std::vector<std::string> kLabDrapeOutputs = {"shadow.png", "frame_rest.obj"};
// "frame_NNNN.obj, stats.csv, ..." for messages and help.
std::string output_list(const std::vector<std::string>& outputs);
// The frame number of a file named "frame_NNNN" + suffix (".obj"), or -1 for any other name.
int frame_number(const std::string& name, const std::string& suffix);

// Makes `dir` ready for outputs: created if missing; if not empty, refused unless `force`, and
// then only the files in `outputs` are removed from it, nothing else (main.cpp).
void prepare_output(const std::filesystem::path& dir, bool force,
                    const std::vector<std::string>& outputs);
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
  double edge = 0.0075;             // m, mesh spacing
  double ramp = DrapeSetup{}.ramp;  // periods over which gravity grows (DrapeSetup::ramp)
  std::string out;
  bool force = false;
  std::vector<std::string> sets;
  std::uint64_t seed = 0;  // the specimen's waviness (DrapeSetup::seed), 0 = flat
  int seeds = 0;           // > 0: seeds 1 .. seeds, with mean and spread
};
int lab_drape(const DrapeOptions& o);

}  // namespace drape::cli
