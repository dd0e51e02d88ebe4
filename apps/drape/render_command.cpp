// `drape render`, `drape run --render` and the preview picture: the scene's colliders and the
// cloth drawn by the headless renderer, one camera for a whole run, and ffmpeg for the video.
#include "render_command.h"

#include "command.h"
#include "output_folder.h"
#include "progress.h"

#include <drape/drape.h>

#include <fmt/format.h>
#include <spawn.h>
#include <sys/wait.h>
#include <cerrno>
#include <cstring>

extern char** environ;

namespace fs = std::filesystem;

namespace drape::cli {

namespace {

struct RenderOptions {
  std::string dir;            // a finished `drape run` folder
  bool force = false;         // replace earlier pictures
  bool video = true;          // also an MP4 when ffmpeg is there
  int width = 0, height = 0;  // 0: the scene's [render] size
};

// A camera for the whole run: fitted to the cloth at rest and the colliders at t = 0, so that
// the video does not move with the cloth.
RenderCamera run_camera(const Settings& settings, const ColliderGeometry& colliders,
                        const Simulation& sim, int width, int height) {
  RenderScene scene;
  colliders.add_to(scene, 0.0);
  const Model& m = sim.model();
  std::vector<Vec3> rest(m.particle_count);
  for (std::size_t i = 0; i < m.particle_count; ++i)
    rest[i] = Vec3(m.rest_x[i], m.rest_y[i], m.rest_z[i]);
  set_cloth(scene, rest, m.triangles);
  return default_camera(settings, scene, double(width) / double(height));
}

}  // namespace

FrameRenderer::FrameRenderer(const Settings& settings, const Simulation& sim, int width, int height)
    : settings_(settings),
      colliders_(settings),
      camera_(run_camera(settings, colliders_, sim, width, height)),
      renderer_(std::make_unique<OffscreenRenderer>(width, height, settings.render.samples)) {}

FrameRenderer::~FrameRenderer() = default;

Image FrameRenderer::render(const Simulation& sim) {
  RenderScene scene;
  colliders_.add_to(scene, sim.state().time);
  set_cloth(scene, sim, DrawOptions{});
  return renderer_->render(scene, camera_, settings_.render, DrawOptions{});
}

Image FrameRenderer::render(const std::vector<Vec3>& positions,
                            const std::vector<std::int32_t>& triangles, double t) {
  RenderScene scene;
  colliders_.add_to(scene, t);
  set_cloth(scene, positions, triangles);
  return renderer_->render(scene, camera_, settings_.render, DrawOptions{});
}

bool encode_video(const fs::path& dir, double fps) {
  const std::string pattern = (dir / "render" / "frame_*.png").string();
  const std::string out = (dir / "video.mp4").string();
  const std::string rate = fmt::format("{}", fps);
  // Even sizes for yuv420p; H.264 where the build has it.
  std::vector<std::string> args = {"ffmpeg",        "-y",         "-loglevel",
                                   "error",         "-framerate", rate,
                                   "-pattern_type", "glob",       "-i",
                                   pattern,         "-vf",        "pad=ceil(iw/2)*2:ceil(ih/2)*2",
                                   "-c:v",          "libx264",    "-pix_fmt",
                                   "yuv420p",       out};
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  const int spawned = posix_spawnp(&pid, "ffmpeg", nullptr, nullptr, argv.data(), environ);
  if (spawned != 0) {
    fmt::print(stderr,
               "drape: warning: no video: ffmpeg could not be started ({}); the PNG frames are "
               "in {}\n",
               std::strerror(spawned), (dir / "render").string());
    return false;
  }
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    fmt::print(stderr, "drape: warning: ffmpeg failed making {}; the PNG frames are in {}\n", out,
               (dir / "render").string());
    std::error_code ec;
    fs::remove(out, ec);
    return false;
  }
  return true;
}

void write_preview(const Settings& settings, const Simulation& sim, const fs::path& file) {
  try {
    FrameRenderer r(settings, sim, settings.render.width, settings.render.height);
    write_png_rgb(file.string(), r.render(sim));
  } catch (const Error& e) {
    if (e.kind() != ErrorKind::kIo) throw;
    fmt::print(stderr, "drape: warning: no preview picture: {}\n", e.what());
  }
}

namespace {

int render_folder(const RenderOptions& o) {
  const fs::path dir(o.dir);
  std::error_code ec;
  if (!fs::is_directory(dir, ec))
    throw Error(ErrorKind::kIo, fmt::format("{}: no such folder", dir.string()));
  const fs::path record_path = dir / "run.toml";
  if (!fs::exists(record_path, ec))
    throw Error(ErrorKind::kInput,
                fmt::format("{}: not a drape run folder (no run.toml; `drape run` writes it)",
                            dir.string()));
  const RunRecord record = read_run_record(record_path.string());
  std::vector<Override> sets;
  for (const std::string& s : record.sets) sets.push_back(parse_override(s));
  Settings settings = load_scene(record.scene, sets);
  if (o.width > 0) settings.render.width = o.width;
  if (o.height > 0) settings.render.height = o.height;
  const std::vector<int> frames = obj_frames(dir);
  if (frames.empty())
    throw Error(ErrorKind::kInput,
                fmt::format("{}: no frame_NNNN.obj files to render (was the run made with "
                            "[output] obj = false?)",
                            dir.string()));
  const fs::path pictures = dir / "render";
  if (fs::is_directory(pictures, ec) && !fs::is_empty(pictures, ec) && !o.force)
    throw Error(ErrorKind::kIo, fmt::format("{}: already holds pictures; pass --force to replace "
                                            "them",
                                            pictures.string()));
  if (fs::exists(dir / "video.mp4", ec) && !o.force)
    throw Error(ErrorKind::kIo, fmt::format("{}: exists; pass --force to replace it",
                                            (dir / "video.mp4").string()));
  prepare_pictures(pictures);
  const Simulation sim(settings);  // the model at rest frames the camera
  FrameRenderer renderer(settings, sim, settings.render.width, settings.render.height);
  fmt::print("drape: rendering {} frames of {} ({} x {}) into {}/\n", frames.size(), settings.name,
             settings.render.width, settings.render.height, pictures.string());
  Progress progress(int(frames.size()), true);
  std::vector<Vec3> positions;
  std::vector<std::int32_t> triangles;
  int done = 0;
  for (int f : frames) {
    read_obj_frame((dir / frame_file_name(f)).string(), positions, triangles);
    const Image image = renderer.render(positions, triangles, double(f) / record.fps);
    write_png_rgb((pictures / picture_file_name(f)).string(), image);
    progress.update(++done);
  }
  progress.finish();
  if (o.video && frames.size() > 1 && encode_video(dir, double(record.fps) / double(record.every)))
    fmt::print("  video:           {}\n", (dir / "video.mp4").string());
  fmt::print("  pictures:        {}/frame_NNNN.png\n", pictures.string());
  return 0;
}

}  // namespace

void add_render_command(CLI::App& parent) {
  const auto o = std::make_shared<RenderOptions>();
  CLI::App* cmd = parent.add_subcommand(
      "render", "render a finished run folder's frames to PNG pictures and an MP4 video");
  cmd->add_option("dir", o->dir, "the run's output folder")->required();
  cmd->add_flag("--force,-f", o->force, "replace pictures rendered earlier");
  cmd->add_option("--width", o->width, "picture width (default: [render] width)")
      ->check(CLI::Range(16, 8192));
  cmd->add_option("--height", o->height, "picture height (default: [render] height)")
      ->check(CLI::Range(16, 8192));
  cmd->add_flag("!--no-video", o->video, "PNG pictures only, no MP4");
  run_on_parse(*cmd, [o] { return render_folder(*o); });
}

}  // namespace drape::cli
