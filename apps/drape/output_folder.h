// The commands' output folders (apps/drape/output_folder.cpp): the files each command writes,
// how a folder is made ready for them, and the frames a finished run folder holds.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace drape::cli {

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
inline const std::vector<std::string> kLabValidateOutputs = {"validation.csv", "validation.png"};
// "frame_NNNN.obj, stats.csv, ..." for messages and help.
std::string output_list(const std::vector<std::string>& outputs);
// The frame number of a file named "frame_NNNN" + suffix (".obj"), or -1 for any other name.
int frame_number(const std::string& name, const std::string& suffix);
// The numbers of the folder's frame_NNNN.obj files, sorted (listed, not every number up to
// run.toml's `frames` tried); none when the folder holds none or cannot be read.
std::vector<int> obj_frames(const std::filesystem::path& dir);

// An exclusive lock (flock) on a folder for as long as a command writes it, so that a second
// drape given the same folder (a run, a resume) is refused instead of mixing its files in. The
// lock goes with the process, so a killed run leaves none behind.
class FolderLock {
 public:
  // Takes the lock on `dir`, created first when `create` (a fresh run's folder); throws
  // Error(kIo) when another process holds it, or the folder is not one.
  FolderLock(const std::filesystem::path& dir, bool create);
  ~FolderLock();
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;

 private:
  int fd_ = -1;
};

// Makes `dir` ready for outputs: created if missing; if not empty, refused unless `force`, and
// then only the files in `outputs` are removed from it, nothing else.
void prepare_output(const std::filesystem::path& dir, bool force,
                    const std::vector<std::string>& outputs);
// Makes `dir` (a run folder's render/) ready for pictures: created if missing, and drape's own
// frame_NNNN.png in it removed; nothing else is touched.
void prepare_pictures(const std::filesystem::path& dir);

}  // namespace drape::cli
