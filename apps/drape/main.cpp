// The drape command line: run, scenes, info, bench, materials, lab. Uses only the public API.
#include <drape/drape.h>

#include "lab_commands.h"
#include "progress.h"
#include "render_commands.h"
#include "viewer.h"

#include <fmt/format.h>
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <numeric>

namespace fs = std::filesystem;
using namespace drape;

#if defined(__SANITIZE_ADDRESS__)
// LeakSanitizer (the sanitizer build): allocations that the OpenGL driver, the X client
// libraries, GLFW and the UndefinedBehaviorSanitizer runtime keep for the life of the process.
// drape's own code is not listed, so a leak there still fails the run.
extern "C" const char* __lsan_default_suppressions() {
  return "leak:libLLVM\nleak:swrast_dri\nleak:libgallium\nleak:libEGL_mesa\nleak:libGLX_mesa\n"
         "leak:libglapi\nleak:libGL.so\nleak:libEGL.so\nleak:libX11\nleak:libxcb\n"
         "leak:libglfw\nleak:libdrm\nleak:libepoxy\nleak:libubsan.so\n";
}
#endif

namespace {

constexpr int kExitInput = 2, kExitIo = 3, kExitBlowUp = 4;

int exit_code(ErrorKind kind) {
  switch (kind) {
    case ErrorKind::kInput:
      return kExitInput;
    case ErrorKind::kIo:
      return kExitIo;
    case ErrorKind::kBlowUp:
      return kExitBlowUp;
  }
  return 1;
}

std::vector<Override> parse_overrides(const std::vector<std::string>& sets) {
  std::vector<Override> out;
  for (const std::string& s : sets) out.push_back(parse_override(s));
  return out;
}

bool is_drape_output(const fs::path& p) {
  const std::string name = p.filename().string();
  return name == "stats.csv" || name == "tears.csv" || name == "shadow.png" ||
         name == "preview.png" || name == "run.toml" || name == "video.mp4" ||
         (name.starts_with("frame_") && (name.ends_with(".obj") || name.ends_with(".obj.part")));
}

bool is_drape_picture(const fs::path& p) {
  const std::string name = p.filename().string();
  return name.starts_with("frame_") && (name.ends_with(".png") || name.ends_with(".png.part"));
}

}  // namespace

// An empty or new folder is used as is. A non-empty one is refused unless --force, and then
// only drape's own files in it (frame_*.obj, stats.csv, tears.csv, shadow.png) are removed; nothing
// else is touched.
void cli::prepare_output(const fs::path& dir, bool force) {
  std::error_code ec;
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec))
    throw Error(ErrorKind::kIo, fmt::format("{}: exists and is not a folder", dir.string()));
  if (fs::is_directory(dir, ec) && !fs::is_empty(dir, ec)) {
    if (!force)
      throw Error(ErrorKind::kIo,
                  fmt::format("{}: the output folder is not empty; pass --force to replace the "
                              "drape outputs in it, or choose another with --out DIR",
                              dir.string()));
    for (const auto& entry : fs::directory_iterator(dir))
      if (entry.is_regular_file() && is_drape_output(entry.path())) fs::remove(entry.path());
    if (fs::is_directory(dir / "render", ec)) cli::prepare_pictures(dir / "render");
  }
  fs::create_directories(dir, ec);
  if (ec)
    throw Error(ErrorKind::kIo, fmt::format("{}: cannot create: {}", dir.string(), ec.message()));
}

void cli::prepare_pictures(const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir, ec))
    throw Error(ErrorKind::kIo, fmt::format("{}: cannot create the folder", dir.string()));
  for (const auto& entry : fs::directory_iterator(dir))
    if (entry.is_regular_file() && is_drape_picture(entry.path())) fs::remove(entry.path());
}

namespace {

using cli::prepare_output;

struct RunOptions {
  std::string scene = kDefaultScene;
  std::string out;
  int frames = 0;
  std::vector<std::string> sets;
  bool force = false;
  bool quiet = false;
  bool render = false;  // every written frame as a picture, and a video
};

int run(const RunOptions& o) {
  Settings settings = load_scene(o.scene, parse_overrides(o.sets));
  const int frames = o.frames > 0 ? o.frames : settings.simulation.frame_count();
  const fs::path dir = !o.out.empty()                 ? fs::path(o.out)
                       : !settings.output.dir.empty() ? fs::path(settings.output.dir)
                                                      : fs::path("out") / settings.name;
  Simulation sim(settings);  // validates the model before anything is written
  prepare_output(dir, o.force);
  const bool write_obj_frames = settings.output.obj;
  const int every = settings.output.every;
  const Model& model = sim.model();
  if (!o.quiet)
    fmt::print("drape: {} ({}), {} particles, {} springs, {} frames at {} fps, dt = {:.3g} s, {}\n",
               settings.name, settings.source, model.particle_count, model.springs.size(), frames,
               settings.simulation.fps, sim.dt(), settings.simulation.solver);
  RunRecord record;
  record.scene = settings.base_dir.empty() ? o.scene : fs::absolute(o.scene).string();
  record.sets = o.sets;
  record.frames = frames;
  record.every = every;
  record.fps = settings.simulation.fps;
  write_run_record((dir / "run.toml").string(), record);
  std::unique_ptr<cli::FrameRenderer> pictures;
  if (o.render) {
    cli::prepare_pictures(dir / "render");
    pictures = std::make_unique<cli::FrameRenderer>(settings, sim, settings.render.width,
                                                    settings.render.height);
  }
  StatsWriter stats((dir / "stats.csv").string());
  const bool tearing = settings.tearing.enabled || !settings.cuts.empty();
  std::unique_ptr<TearWriter> tears;
  if (tearing) tears = std::make_unique<TearWriter>((dir / "tears.csv").string());
  // Writes frame f and returns its statistics (computed once: they cost a pass over springs).
  auto write_frame = [&](int f) {
    if (write_obj_frames && f % every == 0)
      write_obj((dir / frame_file_name(f)).string(), model, sim.state());
    if (pictures && f % every == 0)
      write_png_rgb((dir / "render" / picture_file_name(f)).string(), pictures->render(sim));
    const FrameStats frame_stats = sim.stats();
    stats.write(frame_stats);
    if (tears) tears->write(sim.tears());
    return frame_stats;
  };
  write_frame(0);
  cli::Progress progress(frames, !o.quiet);
  const auto begin = std::chrono::steady_clock::now();
  double step_ms = 0.0;
  int done = 0;
  std::size_t worst_penetrations = 0, worst_intersections = 0;  // over all frames
  try {
    for (int f = 1; f <= frames; ++f) {
      sim.advance_frame();
      const FrameStats fs = write_frame(f);
      step_ms += fs.step_ms;
      worst_penetrations = std::max(worst_penetrations, fs.collider_penetrations);
      worst_intersections = std::max(worst_intersections, fs.self_intersections);
      done = f;
      progress.update(f);
    }
  } catch (const Error& e) {
    progress.finish();
    fmt::print(stderr, "drape: error: {}\n", e.what());
    fmt::print(stderr, "drape: frames 0 to {} are complete in {}\n", done, dir.string());
    return exit_code(e.kind());
  }
  progress.finish();
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
  const FrameStats last = sim.stats();
  cli::write_preview(settings, sim, dir / "preview.png");
  const bool video = pictures && frames > 1 &&
                     cli::encode_video(dir, double(settings.simulation.fps) / double(every));
  if (!o.quiet) {
    fmt::print("  frames:          {} ({:.3g} s simulated)\n", frames, last.time);
    fmt::print("  wall time:       {:.2f} s ({:.2f} ms/frame stepping, {:.2f} ms/frame in all)\n",
               wall, step_ms / frames, 1e3 * wall / frames);
    fmt::print("  broken springs:  {}\n", last.broken_springs);
    if (tearing)
      fmt::print("  edges torn:      {} ({} piece{})\n", sim.tears().size(), last.pieces,
                 last.pieces == 1 ? "" : "s");
    fmt::print("  penetrations:    {} at the end, {} at worst (particles inside a collider)\n",
               last.collider_penetrations, worst_penetrations);
    fmt::print("  self-intersect.: {} at the end, {} at worst (crossing triangle pairs{})\n",
               last.self_intersections, worst_intersections,
               settings.collision.self ? "" : "; self-collision is off");
    fmt::print("  max strain:      {:.4f}\n", last.max_strain);
    fmt::print("  output:          {}/ ({}stats.csv{}, run.toml{})\n", dir.string(),
               write_obj_frames ? "frame_NNNN.obj, " : "", tearing ? ", tears.csv" : "",
               fs::exists(dir / "preview.png") ? ", preview.png" : "");
    if (pictures)
      fmt::print("  pictures:        {}/render/frame_NNNN.png{}\n", dir.string(),
                 video ? fmt::format(", {}/video.mp4", dir.string()) : "");
  }
  return 0;
}

int list_scenes() {
  std::size_t width = 0;
  for (const BuiltinScene& s : builtin_scenes()) width = std::max(width, s.name.size());
  for (const BuiltinScene& s : builtin_scenes())
    fmt::print("{:<{}} {}{}\n", s.name, width, s.description,
               s.name == kDefaultScene ? " (default)" : "");
  return 0;
}

int info(const std::string& scene, const std::vector<std::string>& sets) {
  const Settings s = load_scene(scene, parse_overrides(sets));
  const Simulation sim(s);
  const Model& m = sim.model();
  std::size_t by_kind[3] = {0, 0, 0};
  for (SpringKind k : m.springs.kind) ++by_kind[int(k)];
  fmt::print("scene:       {} ({})\n", s.name, s.source);
  if (!s.description.empty()) fmt::print("             {}\n", s.description);
  if (s.cloth.is_grid())
    fmt::print("cloth:       grid {} x {}, {} x {} m{}\n", s.cloth.nu, s.cloth.nv, s.cloth.width,
               s.cloth.height, s.cloth.shape == ClothShape::kDisk ? ", disk" : "");
  else
    fmt::print("cloth:       mesh {}\n", s.cloth.mesh);
  fmt::print("particles:   {}\n", m.particle_count);
  fmt::print("springs:     {} ({} structural, {} shear, {} bending)\n", m.springs.size(),
             by_kind[0], by_kind[1], by_kind[2]);
  if (s.material.bending == BendingModel::kDihedral)
    fmt::print(
        "bending:     dihedral, B = {:.3g} / {:.3g} N*m (warp / weft): {} angle springs, {} "
        "hinges\n",
        s.material.bend_warp, s.material.bend_weft, m.angles.size(), m.hinges.size());
  else
    fmt::print("bending:     the report's skip-one springs, {} N/m\n", s.material.bend_spring);
  fmt::print("triangles:   {}\n", m.triangles.size() / 3);
  fmt::print("mass:        {:.6g} kg ({} kg/m^2)\n", m.total_mass, s.material.density);
  fmt::print("solver:      {}, dt = {:.6g} s ({} fps x {} substeps)\n", s.simulation.solver,
             sim.dt(), s.simulation.fps, s.simulation.substeps);
  fmt::print("frames:      {} ({} s)\n", s.simulation.frame_count(), s.simulation.duration);
  fmt::print("pinned:      {} particles\n", sim.kinematics().pinned.size());
  auto vec = [](const Vec3& v) {
    return fmt::format("({:.4g}, {:.4g}, {:.4g})", v.x(), v.y(), v.z());
  };
  for (const ColliderSettings& c : s.colliders) {
    std::string shape;
    switch (c.type) {
      case ColliderType::kPlane:
        shape = fmt::format("plane through {} normal {}", vec(c.point), vec(c.normal));
        break;
      case ColliderType::kSphere:
        shape = fmt::format("sphere centre {} radius {:.4g} m{}", vec(c.center), c.radius,
                            c.mesh.empty() ? "" : fmt::format(" (fitted to {})", c.mesh));
        break;
      case ColliderType::kCapsule:
        shape = fmt::format("capsule {} to {} radius {:.4g} m", vec(c.from), vec(c.to), c.radius);
        break;
      case ColliderType::kBox:
        shape = fmt::format("box centre {} size {} rotation {} deg", vec(c.center), vec(c.size),
                            vec(c.rotation));
        break;
      case ColliderType::kMesh:
        shape = fmt::format("mesh {} x {} at {} rotation {} deg", c.mesh, c.scale, vec(c.center),
                            vec(c.rotation));
        break;
    }
    std::string motion;
    if (!c.motion.keyframes.empty())
      motion = fmt::format(", {} keyframes", c.motion.keyframes.size());
    else if (c.motion.moves())
      motion = fmt::format(", moving {} m/s, turning {} rad/s from {} s", vec(c.motion.velocity),
                           vec(c.motion.angular_velocity), c.motion.start);
    fmt::print("collider:    {}, friction {} (static {}), thickness {} m{}\n", shape, c.friction,
               c.static_friction, c.thickness, motion);
  }
  fmt::print(
      "contact:     swept test {}; self-collision {}\n", s.collision.continuous ? "on" : "off",
      s.collision.self
          ? fmt::format("on, thickness {} m, friction {} (static {})", s.collision.self_thickness,
                        s.collision.self_friction, s.collision.self_static_friction)
          : std::string("off"));
  if (s.tearing.enabled && s.tearing.model == TearingModel::kThreshold)
    fmt::print("tearing:     threshold, max_force {} N, max_strain {}\n", s.tearing.max_force,
               s.tearing.max_strain);
  else if (s.tearing.enabled)
    fmt::print(
        "tearing:     progressive, strength {} / {} N/m (warp / weft), crack speed {} m/s, "
        "at most {} edge{} per step\n",
        s.tearing.strength_warp, s.tearing.strength_weft, s.tearing.crack_speed,
        s.tearing.max_per_step, s.tearing.max_per_step == 1 ? "" : "s");
  for (const CutSettings& c : s.cuts)
    fmt::print("cut:         at {} s from ({}, {}, {}) to ({}, {}, {})\n", c.time, c.from.x(),
               c.from.y(), c.from.z(), c.to.x(), c.to.y(), c.to.z());
  return 0;
}

struct BenchOptions {
  std::string scene = kDefaultScene;
  int grid = 70;
  std::string solver;
  int frames = 30;
  int repeats = 3;
  int threads = 0;
  int substeps = 0;  // 0: the scene's, scaled with the grid
  bool compare = false;
  std::vector<std::string> sets;  // --set overrides, applied after the options above
};

// One timed run of `frames` frames; returns the final state, ms/frame and its stats.
struct TimedRun {
  State state;
  FrameStats stats;
  double ms_per_frame = 0.0;
  bool blew_up = false;
};

TimedRun timed_run(const Settings& s, int frames) {
  TimedRun r;
  Simulation sim(s);
  const auto begin = std::chrono::steady_clock::now();
  try {
    for (int f = 0; f < frames; ++f) sim.advance_frame();
  } catch (const Error& e) {
    if (e.kind() != ErrorKind::kBlowUp) throw;
    r.blew_up = true;
  }
  r.ms_per_frame =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - begin).count() /
      frames;
  r.state = sim.state();
  r.stats = sim.stats();
  return r;
}

// Every solver on the same scene to t = 1 s, against symplectic Euler at a quarter of its step.
int bench_compare(const BenchOptions& o) {
  const Settings base = load_scene(o.scene);
  if (!base.cloth.is_grid()) throw Error(ErrorKind::kInput, "--compare needs a grid scene");
  const int scaled = substeps_for_grid(base, o.grid);
  const int frames = base.simulation.fps;  // one second
  auto settings = [&](const std::string& solver, int substeps, int iterations, double tol) {
    std::vector<Override> sets = {{"cloth.grid", fmt::format("[{}, {}]", o.grid, o.grid)},
                                  {"simulation.solver", solver},
                                  {"simulation.substeps", std::to_string(substeps)},
                                  {"simulation.iterations", std::to_string(iterations)},
                                  {"simulation.cg_tolerance", fmt::format("{}", tol)}};
    if (o.threads > 0) sets.push_back({"simulation.threads", std::to_string(o.threads)});
    return load_scene(o.scene, sets);
  };
  struct Case {
    std::string solver;
    int substeps, iterations;
    double tol;
  };
  const std::vector<Case> cases = {{"symplectic-euler", scaled, 1, 1e-6},
                                   {"verlet", scaled, 1, 1e-6},
                                   {"explicit-euler", scaled, 1, 1e-6},
                                   {"implicit-euler", 1, 1, 1e-4},
                                   {"implicit-euler", 4, 1, 1e-4},
                                   {"xpbd", 20, 1, 1e-6},
                                   {"xpbd", 20, 4, 1e-6}};
  const TimedRun reference = timed_run(settings("symplectic-euler", 4 * scaled, 1, 1e-6), frames);
  fmt::print(
      "scene {} {}x{}, t = 1 s; reference: symplectic-euler, {} substeps/frame (dt = {:.3g} s)\n",
      base.name, o.grid, o.grid, 4 * scaled, 1.0 / (base.simulation.fps * 4.0 * scaled));
  fmt::print(
      "| solver | dt (s) | substeps | iterations | ms/frame | max strain | RMS error (mm) | max "
      "error (mm) |\n");
  fmt::print("|---|---|---|---|---|---|---|---|\n");
  for (const Case& c : cases) {
    const Settings s = settings(c.solver, c.substeps, c.iterations, c.tol);
    const TimedRun r = timed_run(s, frames);
    if (r.blew_up) {
      fmt::print("| {} | {:.3g} | {} | {} | – | blew up | – | – |\n", c.solver, s.simulation.dt(),
                 c.substeps, c.iterations);
      continue;
    }
    double sum = 0.0, worst = 0.0;
    const std::size_t n = r.state.x.size();
    for (std::size_t i = 0; i < n; ++i) {
      const double d =
          Vec3(r.state.x[i] - reference.state.x[i], r.state.y[i] - reference.state.y[i],
               r.state.z[i] - reference.state.z[i])
              .norm();
      sum += d * d;
      worst = std::max(worst, d);
    }
    const std::string its = c.solver == "implicit-euler"
                                ? fmt::format("CG {}/step", r.stats.solver_iterations / c.substeps)
                                : std::to_string(c.iterations);
    fmt::print("| {} | {:.3g} | {} | {} | {:.1f} | {:.4f} | {:.2f} | {:.1f} |\n", c.solver,
               s.simulation.dt(), c.substeps, its, r.ms_per_frame, r.stats.max_strain,
               1e3 * std::sqrt(sum / double(n)), 1e3 * worst);
  }
  return 0;
}

// Times the step loop (no output). Substeps grow with the grid so that the explicit integrators
// stay stable: their limit dt ~ sqrt(m/k) shrinks like the spacing when k is kept per width.
int bench(const BenchOptions& o) {
  if (o.compare) return bench_compare(o);
  Settings base = load_scene(o.scene);
  std::vector<Override> sets;
  if (base.cloth.is_grid()) {
    sets.push_back({"cloth.grid", fmt::format("[{}, {}]", o.grid, o.grid)});
    sets.push_back({"simulation.substeps",
                    std::to_string(o.substeps > 0 ? o.substeps : substeps_for_grid(base, o.grid))});
  }
  if (!o.solver.empty()) sets.push_back({"simulation.solver", o.solver});
  if (o.threads > 0) sets.push_back({"simulation.threads", std::to_string(o.threads)});
  for (const Override& extra : parse_overrides(o.sets)) sets.push_back(extra);
  const Settings s = load_scene(o.scene, sets);
  std::vector<double> ms_per_frame;
  std::size_t particles = 0, springs = 0;
  for (int r = 0; r < o.repeats; ++r) {
    Simulation sim(s);
    particles = sim.model().particle_count;
    springs = sim.model().springs.size();
    sim.advance_frame();  // warm-up
    const auto begin = std::chrono::steady_clock::now();
    for (int f = 0; f < o.frames; ++f) sim.advance_frame();
    ms_per_frame.push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - begin)
            .count() /
        o.frames);
  }
  std::sort(ms_per_frame.begin(), ms_per_frame.end());
  const double median = ms_per_frame[ms_per_frame.size() / 2];
  const double steps_per_s = s.simulation.substeps * 1e3 / median;
  fmt::print(
      "scene {} grid {}x{} solver {} threads {}: {} particles, {} springs, {} substeps/frame\n",
      s.name, s.cloth.nu, s.cloth.nv, s.simulation.solver,
      s.simulation.threads > 0 ? std::to_string(s.simulation.threads) : "all", particles, springs,
      s.simulation.substeps);
  fmt::print(
      "  {:.3f} ms/frame (median of {} x {} frames), {:.3f} ms/step, {:.3g} particle-steps/s\n",
      median, o.repeats, o.frames, median / s.simulation.substeps, steps_per_s * double(particles));
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"drape: a cloth simulator"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "drape 0.1.0");

  RunOptions run_opts;
  CLI::App* run_cmd = app.add_subcommand("run", "run a scene and write OBJ frames and stats.csv");
  run_cmd->add_option("scene", run_opts.scene, "scene file or built-in name (default: drape)");
  run_cmd->add_option("--out,-o", run_opts.out,
                      "output folder (default: [output] dir or out/<scene>)");
  run_cmd->add_option("--frames,-n", run_opts.frames, "number of frames (default: duration x fps)")
      ->check(CLI::PositiveNumber);
  run_cmd->add_option("--set,-s", run_opts.sets,
                      "override a scene key: key.path=value (repeatable)");
  run_cmd->add_flag("--force,-f", run_opts.force, "replace drape outputs in a non-empty folder");
  run_cmd->add_flag("--quiet,-q", run_opts.quiet, "no progress bar and no summary");
  run_cmd->add_flag("--render,-r", run_opts.render,
                    "also render every written frame to render/frame_NNNN.png and, with "
                    "ffmpeg, video.mp4");

  cli::RenderOptions render_opts;
  CLI::App* render_cmd = app.add_subcommand(
      "render", "render a finished run folder's frames to PNG pictures and an MP4 video");
  render_cmd->add_option("dir", render_opts.dir, "the run's output folder")->required();
  render_cmd->add_flag("--force,-f", render_opts.force, "replace pictures rendered earlier");
  render_cmd->add_option("--width", render_opts.width, "picture width (default: [render] width)")
      ->check(CLI::Range(16, 8192));
  render_cmd
      ->add_option("--height", render_opts.height, "picture height (default: [render] height)")
      ->check(CLI::Range(16, 8192));
  render_cmd->add_flag("!--no-video", render_opts.video, "PNG pictures only, no MP4");

  cli::ViewOptions view_opts;
  CLI::App* view_cmd = app.add_subcommand("view", "open a scene in the interactive viewer");
  view_cmd->add_option("scene", view_opts.scene, "scene file or built-in name (default: drape)");
  view_cmd->add_option("--set,-s", view_opts.sets, "override a scene key: key.path=value");
  CLI::Option* view_frames =
      view_cmd
          ->add_option("--frames", view_opts.frames,
                       "show this many frames, then exit (for scripts and tests; default: until "
                       "closed)")
          ->check(CLI::PositiveNumber);
  view_cmd
      ->add_option("--screenshot", view_opts.screenshot,
                   "write a PNG of the window at the last of --frames")
      ->needs(view_frames);
  view_cmd->add_option("--script", view_opts.script,
                       "a file of timed inputs to play (see docs/viewer.md)");
  view_cmd->add_option("--width", view_opts.width, "window width")->check(CLI::Range(64, 8192));
  view_cmd->add_option("--height", view_opts.height, "window height")->check(CLI::Range(64, 8192));

  CLI::App* scenes_cmd = app.add_subcommand("scenes", "list the built-in scenes");

  std::string info_scene;
  std::vector<std::string> info_sets;
  CLI::App* info_cmd =
      app.add_subcommand("info", "print a scene's particles, springs, dt and mass");
  info_cmd->add_option("scene", info_scene, "scene file or built-in name")->required();
  info_cmd->add_option("--set,-s", info_sets, "override a scene key: key.path=value");

  BenchOptions bench_opts;
  CLI::App* bench_cmd = app.add_subcommand("bench", "time the step loop");
  bench_cmd->add_option("--scene", bench_opts.scene, "scene to time (default: drape)");
  bench_cmd->add_option("--grid", bench_opts.grid, "grid size N (N x N particles)")
      ->check(CLI::Range(2, 4096));
  bench_cmd->add_option("--solver", bench_opts.solver, "solver name");
  bench_cmd->add_option("--frames", bench_opts.frames, "timed frames per repeat")
      ->check(CLI::PositiveNumber);
  bench_cmd->add_option("--threads", bench_opts.threads, "worker threads (default: all cores)")
      ->check(CLI::Range(1, 256));
  bench_cmd
      ->add_option("--substeps", bench_opts.substeps,
                   "substeps per frame (default: the scene's, scaled with the grid)")
      ->check(CLI::PositiveNumber);
  bench_cmd->add_flag(
      "--compare", bench_opts.compare,
      "run every solver to t = 1 s against a small-step reference and print a table");
  bench_cmd->add_option("--repeats", bench_opts.repeats, "repeats (the median is printed)")
      ->check(CLI::PositiveNumber);
  bench_cmd->add_option("--set,-s", bench_opts.sets,
                        "override a scene key: key.path=value (e.g. collision.self=true)");

  CLI::App* materials_cmd = app.add_subcommand("materials", "list the material library");

  CLI::App* lab_cmd = app.add_subcommand("lab", "the textile lab's standard fabric tests");
  lab_cmd->require_subcommand(1);
  cli::CantileverOptions cantilever_opts;
  CLI::App* cantilever_cmd =
      lab_cmd->add_subcommand("cantilever", "ASTM D1388 cantilever bending test");
  cantilever_cmd->add_option("material", cantilever_opts.material, "library material")->required();
  cantilever_cmd
      ->add_option("--direction", cantilever_opts.direction,
                   "strip direction: warp, weft, or bias (45 degrees to both, and to the grid)")
      ->check(CLI::IsMember({"warp", "weft", "bias"}));
  cantilever_cmd->add_option("--segments", cantilever_opts.segments, "elements along the overhang")
      ->check(CLI::Range(4, 2000));
  cantilever_cmd->add_option("--set,-s", cantilever_opts.sets,
                             "override a key of the generated scene: key.path=value");
  cli::DrapeOptions drape_opts;
  CLI::App* drape_cmd = lab_cmd->add_subcommand("drape", "Cusick drape test (BS 5058, ISO 9073-9)");
  drape_cmd->add_option("material", drape_opts.material, "library material")->required();
  drape_cmd->add_option("--edge", drape_opts.edge, "mesh spacing in metres (default 0.0075)")
      ->check(CLI::Range(0.001, 0.05));
  drape_cmd->add_option("--out,-o", drape_opts.out,
                        "folder for the shadow PNG and final OBJ (default out/lab-drape-MATERIAL)");
  drape_cmd->add_flag("--force,-f", drape_opts.force,
                      "replace drape outputs in a non-empty folder");
  drape_cmd->add_option("--set,-s", drape_opts.sets,
                        "override a key of the generated scene: key.path=value");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : kExitInput;
  }
  try {
    if (*run_cmd) return run(run_opts);
    if (*render_cmd) return cli::render_folder(render_opts);
    if (*view_cmd) return cli::view(view_opts);
    if (*scenes_cmd) return list_scenes();
    if (*info_cmd) return info(info_scene, info_sets);
    if (*bench_cmd) return bench(bench_opts);
    if (*materials_cmd) return cli::list_materials();
    if (*cantilever_cmd) return cli::lab_cantilever(cantilever_opts);
    if (*drape_cmd) return cli::lab_drape(drape_opts);
  } catch (const Error& e) {
    fmt::print(stderr, "drape: error: {}\n", e.what());
    return exit_code(e.kind());
  } catch (const std::exception& e) {
    fmt::print(stderr, "drape: error: {}\n", e.what());
    return 1;
  }
  return 0;
}
