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

// A square of side 2 * half centred under `point`, in the plane of `normal`, facing it.
CacheMesh ground(const Vec3& point, const Vec3& normal, double half, const std::string& name) {
  const Vec3 n = normal.normalized();
  const Vec3 any = std::abs(n.x()) < 0.9 ? Vec3(1, 0, 0) : Vec3(0, 1, 0);
  const Vec3 a = n.cross(any).normalized() * half, b = n.cross(a).normalized() * half;
  CacheMesh m;
  m.name = name;
  const Vec3 corners[4] = {point - a - b, point + a - b, point + a + b, point - a + b};
  for (const Vec3& c : corners)
    m.positions.insert(m.positions.end(), {float(c.x()), float(c.y()), float(c.z())});
  // Counter-clockwise seen from the side the normal points to: (a x b) . n > 0 for this order.
  const bool ccw = a.cross(b).dot(n) > 0.0;
  m.triangles = ccw ? std::vector<std::int32_t>{0, 1, 2, 0, 2, 3}
                    : std::vector<std::int32_t>{0, 2, 1, 0, 3, 2};
  return m;
}

}  // namespace

CacheColliders::CacheColliders(const Settings& settings, double ground_half_size)
    : geometry_(settings), half_size_(ground_half_size) {}

const std::vector<CacheMesh>& CacheColliders::at(double t) {
  scene_.solids.clear();
  scene_.planes.clear();
  geometry_.add_to(scene_, t);
  meshes_.resize(scene_.solids.size() + scene_.planes.size());
  for (std::size_t i = 0; i < scene_.solids.size(); ++i) {
    meshes_[i].name = fmt::format("collider_{}", i);
    meshes_[i].positions = scene_.solids[i].positions;
    meshes_[i].triangles = scene_.solids[i].triangles;
  }
  for (std::size_t i = 0; i < scene_.planes.size(); ++i)
    meshes_[scene_.solids.size() + i] = ground(scene_.planes[i].point, scene_.planes[i].normal,
                                               half_size_, fmt::format("ground_{}", i));
  return meshes_;
}

RunCaches::RunCaches(const Settings& settings, const fs::path& dir, double half_size)
    : writer(dir.string(), formats_of(settings.output.caches),
             double(settings.simulation.fps) / double(settings.output.every)),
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

double ground_half_size(const std::vector<Vec3>& positions) {
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::max()), hi = -lo;
  for (const Vec3& p : positions) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  return positions.empty() ? 1.0 : std::max(0.5, (hi - lo).maxCoeff());
}

namespace {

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
                     double(record.fps) / double(record.every));
  CacheColliders colliders(settings, ground_half_size(positions));
  fmt::print("drape: exporting {} frames of {} to {}\n", frames.size(), dir.string(), o.formats);
  Progress progress(int(frames.size()), true);
  int done = 0;
  for (int f : frames) {
    read_obj_frame((dir / frame_file_name(f)).string(), positions, triangles);
    const double t = double(f) / double(record.fps);
    writer.add_frame(t, positions, triangles, colliders.at(t));
    progress.update(++done);
  }
  progress.finish();
  for (const std::string& path : writer.finish()) fmt::print("  wrote:           {}\n", path);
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
