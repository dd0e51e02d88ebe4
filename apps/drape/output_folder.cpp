// Output folders: a non-empty one is taken only with --force, and then only the command's own
// files in it are replaced; the frames of a run folder, listed.
#include "output_folder.h"

#include <drape/error.h>

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/file.h>
#include <unistd.h>
#include <algorithm>
#include <cerrno>
#include <cstring>
#include <system_error>

namespace fs = std::filesystem;

namespace drape::cli {

namespace {

// Whether `name` is the file `pattern` names ("frame_NNNN.obj": any frame number) or its
// ".part" temporary.
bool is_output(const std::string& name, const std::string& pattern) {
  const std::string base = name.ends_with(".part") ? name.substr(0, name.size() - 5) : name;
  const std::size_t n = pattern.find("NNNN");
  if (n == std::string::npos) return base == pattern;
  return frame_number(base, pattern.substr(n + 4)) >= 0;
}

// Removes the regular files of `dir` that `patterns` name (those without a folder part).
void remove_outputs(const fs::path& dir, const std::vector<std::string>& patterns) {
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (!entry.is_regular_file()) continue;
    const std::string name = entry.path().filename().string();
    if (std::any_of(patterns.begin(), patterns.end(), [&](const std::string& p) {
          return p.find('/') == std::string::npos && is_output(name, p);
        }))
      fs::remove(entry.path());
  }
}

}  // namespace

std::string output_list(const std::vector<std::string>& outputs) {
  std::string list;
  for (const std::string& o : outputs) list += (list.empty() ? "" : ", ") + o;
  return list;
}

int frame_number(const std::string& name, const std::string& suffix) {
  const std::string prefix = "frame_";
  if (name.size() < prefix.size() + 4 + suffix.size() || !name.starts_with(prefix) ||
      !name.ends_with(suffix))
    return -1;
  const std::string digits =
      name.substr(prefix.size(), name.size() - prefix.size() - suffix.size());
  if (digits.size() > 9 || digits.find_first_not_of("0123456789") != std::string::npos) return -1;
  return std::stoi(digits);
}

std::vector<int> obj_frames(const fs::path& dir) {
  std::vector<int> frames;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir, ec))
    if (const int f = frame_number(entry.path().filename().string(), ".obj");
        f >= 0 && entry.is_regular_file(ec))
      frames.push_back(f);
  std::sort(frames.begin(), frames.end());
  return frames;
}

FolderLock::FolderLock(const fs::path& dir, bool create) {
  std::error_code ec;
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec))
    throw Error(ErrorKind::kIo, fmt::format("{}: exists and is not a folder", dir.string()));
  if (create) fs::create_directories(dir, ec);
  if (ec)
    throw Error(ErrorKind::kIo, fmt::format("{}: cannot create: {}", dir.string(), ec.message()));
  fd_ = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd_ < 0)
    throw Error(ErrorKind::kIo,
                fmt::format("{}: cannot open the folder: {}", dir.string(), std::strerror(errno)));
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    const int error = errno;
    ::close(fd_);
    fd_ = -1;
    throw Error(
        ErrorKind::kIo,
        error == EWOULDBLOCK
            ? fmt::format("{}: another drape is writing this folder (a run or a resume "
                          "that has not ended); wait for it, or choose another folder",
                          dir.string())
            : fmt::format("{}: cannot lock the folder: {}", dir.string(), std::strerror(error)));
  }
}

FolderLock::~FolderLock() {
  if (fd_ >= 0) ::close(fd_);  // closing releases the lock
}

// An empty or new folder is used as is. A non-empty one is refused unless --force, and then
// only the command's own files in it (`outputs`) are removed; nothing else is touched.
void prepare_output(const fs::path& dir, bool force, const std::vector<std::string>& outputs) {
  std::error_code ec;
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec))
    throw Error(ErrorKind::kIo, fmt::format("{}: exists and is not a folder", dir.string()));
  if (fs::is_directory(dir, ec) && !fs::is_empty(dir, ec)) {
    if (!force)
      throw Error(ErrorKind::kIo,
                  fmt::format("{}: the output folder is not empty; pass --force to replace the "
                              "drape outputs in it ({}), or choose another with --out DIR",
                              dir.string(), output_list(outputs)));
    remove_outputs(dir, outputs);
    if (std::find(outputs.begin(), outputs.end(), "render/frame_NNNN.png") != outputs.end() &&
        fs::is_directory(dir / "render", ec))
      prepare_pictures(dir / "render");
  }
  fs::create_directories(dir, ec);
  if (ec)
    throw Error(ErrorKind::kIo, fmt::format("{}: cannot create: {}", dir.string(), ec.message()));
}

void prepare_pictures(const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir, ec))
    throw Error(ErrorKind::kIo, fmt::format("{}: cannot create the folder", dir.string()));
  remove_outputs(dir, {"frame_NNNN.png"});
}

}  // namespace drape::cli
