#include "export_command.h"

#include <drape/drape.h>

#include "command.h"
#include "output_folder.h"
#include "progress.h"

#include <fmt/format.h>
#include <algorithm>
#include <limits>

namespace fs = std::filesystem;

namespace drape::cli {

namespace {

struct ExportOptions {
  std::string dir;
  std::string formats;  // "glb", "pc2,mdd", ...
  bool force = false;
};

std::vector<CacheFormat> formats_of(const std::vector<std::string>& names) {
  std::vector<CacheFormat> out;
  for (const std::string& n : names)
    if (const auto f = cache_format(n)) out.push_back(*f);
  return out;
}

}  // namespace

RunCaches::RunCaches(const Settings& settings, const fs::path& dir, double half_size)
    : writer(dir.string(), formats_of(settings.output.caches),
             double(settings.simulation.fps) / double(settings.output.every),
             settings.output.every),
      colliders(settings, half_size) {}

std::unique_ptr<RunCaches> make_run_caches(const Settings& settings, const fs::path& dir,
                                           double ground_half_size) {
  if (settings.output.caches.empty()) return nullptr;
  return std::make_unique<RunCaches>(settings, dir, ground_half_size);
}

void check_cache_sizes(const Settings& settings, std::size_t particles, int frames) {
  const auto& c = settings.output.caches;
  if (std::find(c.begin(), c.end(), "glb") == c.end()) return;
  const double samples = double(frames / settings.output.every + 1);
  const double bytes =
      samples * (double(cache_bytes_per_frame(CacheFormat::kGlb, particles)) + 4.0 * samples);
  if (bytes > double(std::numeric_limits<std::uint32_t>::max()))
    throw Error(ErrorKind::kInput,
                fmt::format("output.formats: the .glb of {} particles x {} frames would be "
                            "{:.3g} GiB, past the format's 4 GiB limit (a 32-bit length); use "
                            "pc2, mdd or usda for it, or raise output.every",
                            particles, std::int64_t(samples), bytes / double(1u << 30)));
}

namespace {

struct Frame {
  std::vector<Vec3> positions;
  std::vector<std::int32_t> triangles;
  std::vector<float> uv;  // 2 per vertex, from the OBJ's vt lines
};

// Every OBJ frame into the writer, with the texture coordinates that let it find a torn
// vertex's source as the run did. A frame with fewer vertices than the one before cannot be of
// the same run (a cloth gains vertices by tearing and never loses one): Error(kInput).
void write_frames(const fs::path& dir, const std::vector<int>& frames, const RunRecord& record,
                  CacheWriter& writer, CacheColliders& colliders) {
  Progress progress(int(frames.size()), true);
  Frame frame;
  int done = 0;
  std::size_t before = 0;
  std::string before_path;
  for (int f : frames) {
    const std::string path = (dir / frame_file_name(f)).string();
    read_obj_frame(path, frame.positions, frame.triangles, frame.uv);
    if (frame.positions.size() < before)
      throw Error(ErrorKind::kInput,
                  fmt::format("{}: {} vertices, fewer than the {} of {}: not a frame of the same "
                              "run (a cloth gains vertices by tearing, never loses one)",
                              path, frame.positions.size(), before, before_path));
    const double t = double(f) / double(record.fps);
    writer.add_frame(t, frame.positions, frame.triangles, frame.uv, colliders.at(t));
    before = frame.positions.size(), before_path = path;
    progress.update(++done);
  }
  progress.finish();
}

int export_run(const ExportOptions& o) {
  const fs::path dir(o.dir);
  std::error_code ec;
  if (!fs::is_regular_file(dir / "run.toml", ec))
    throw Error(ErrorKind::kInput,
                fmt::format("{}: not a drape run folder (no run.toml; `drape run` writes it)",
                            dir.string()));
  const RunRecord record = read_run_record((dir / "run.toml").string());
  std::vector<Override> sets;
  for (const std::string& s : record.sets) sets.push_back(parse_override(s));
  sets.push_back(Override{"output.formats", o.formats});
  const Settings settings = load_scene(record.scene, sets);
  if (settings.output.obj)
    throw Error(ErrorKind::kInput,
                "--format: the OBJ frames are what export reads; name the "
                "formats to write (pc2, mdd, glb, usda)");
  for (const std::string& name : settings.output.caches) {
    const fs::path file = dir / cache_file_name(*cache_format(name));
    if (fs::exists(file, ec) && !o.force)
      throw Error(ErrorKind::kIo,
                  fmt::format("{}: exists; pass --force to replace it", file.string()));
  }
  const std::vector<int> frames = obj_frames(dir);
  if (frames.empty())
    throw Error(ErrorKind::kInput, fmt::format("{}: no frame_NNNN.obj files to export (was the "
                                               "run made without \"obj\" in output.formats?)",
                                               dir.string()));
  std::vector<Vec3> positions;
  std::vector<std::int32_t> triangles;
  read_obj_frame((dir / frame_file_name(frames.front())).string(), positions, triangles);
  check_cache_sizes(settings, positions.size(), frames.back());
  CacheWriter writer(dir.string(), formats_of(settings.output.caches),
                     double(record.fps) / double(record.every), record.every);
  CacheColliders colliders(settings, ground_half_size(positions));
  fmt::print("drape: exporting {} frames of {} to {}\n", frames.size(), dir.string(), o.formats);
  try {
    write_frames(dir, frames, record, writer, colliders);
    for (const std::string& path : writer.finish()) fmt::print("  wrote:           {}\n", path);
  } catch (...) {
    writer.discard();  // a failed export has nothing to resume
    throw;
  }
  return 0;
}

}  // namespace

void add_export_command(CLI::App& parent) {
  const auto o = std::make_shared<ExportOptions>();
  CLI::App* cmd = parent.add_subcommand(
      "export",
      "convert a finished run folder's OBJ frames to PC2, MDD, glTF (.glb) or USD "
      "(.usda), without simulating again");
  cmd->add_option("dir", o->dir, "the run's output folder")->required();
  cmd->add_option("--format", o->formats, "formats, comma-separated: pc2, mdd, glb, usda")
      ->required();
  cmd->add_flag("--force,-f", o->force, "replace caches written earlier");
  run_on_parse(*cmd, [o] { return export_run(*o); });
}

}  // namespace drape::cli
