// The drape command line: run, export, scenes, info, bench, materials, lab. Uses only the public
// API.
#include <drape/drape.h>

#include "bench_command.h"
#include "export_command.h"
#include "lab_command.h"
#include "progress.h"
#include "render_command.h"
#include "run_command.h"
#include "sweep_command.h"
#include "validate_command.h"
#include "viewer/viewer.h"

#include <fmt/format.h>
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <filesystem>
#include <memory>
#include <tuple>
#include <utility>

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

// Whether `name` is the file `pattern` names ("frame_NNNN.obj": any frame number) or its
// ".part" temporary.
bool is_output(const std::string& name, const std::string& pattern) {
  const std::string base = name.ends_with(".part") ? name.substr(0, name.size() - 5) : name;
  const std::size_t n = pattern.find("NNNN");
  if (n == std::string::npos) return base == pattern;
  return cli::frame_number(base, pattern.substr(n + 4)) >= 0;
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

std::string cli::output_list(const std::vector<std::string>& outputs) {
  std::string list;
  for (const std::string& o : outputs) list += (list.empty() ? "" : ", ") + o;
  return list;
}

int cli::frame_number(const std::string& name, const std::string& suffix) {
  const std::string prefix = "frame_";
  if (name.size() < prefix.size() + 4 + suffix.size() || !name.starts_with(prefix) ||
      !name.ends_with(suffix))
    return -1;
  const std::string digits =
      name.substr(prefix.size(), name.size() - prefix.size() - suffix.size());
  if (digits.size() > 9 || digits.find_first_not_of("0123456789") != std::string::npos) return -1;
  return std::stoi(digits);
}

// An empty or new folder is used as is. A non-empty one is refused unless --force, and then
// only the command's own files in it (`outputs`) are removed; nothing else is touched.
void cli::prepare_output(const fs::path& dir, bool force, const std::vector<std::string>& outputs) {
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
      cli::prepare_pictures(dir / "render");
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
  remove_outputs(dir, {"frame_NNNN.png"});
}

namespace {

int list_scenes() {
  std::size_t width = 0;
  for (const BuiltinScene& s : builtin_scenes()) width = std::max(width, s.name.size());
  for (const BuiltinScene& s : builtin_scenes())
    fmt::print("{:<{}} {}{}\n", s.name, width, s.description,
               s.name == kDefaultScene ? " (default)" : "");
  return 0;
}

std::string vec3_text(const Vec3& v) {
  return fmt::format("({:.4g}, {:.4g}, {:.4g})", v.x(), v.y(), v.z());
}

void print_collider(const ColliderSettings& c) {
  std::string shape;
  switch (c.type) {
    case ColliderType::kPlane:
      shape = fmt::format("plane through {} normal {}", vec3_text(c.point), vec3_text(c.normal));
      break;
    case ColliderType::kSphere:
      shape = fmt::format("sphere centre {} radius {:.4g} m{}", vec3_text(c.center), c.radius,
                          c.mesh.empty() ? "" : fmt::format(" (fitted to {})", c.mesh));
      break;
    case ColliderType::kCapsule:
      shape = fmt::format("capsule {} to {} radius {:.4g} m", vec3_text(c.from), vec3_text(c.to),
                          c.radius);
      break;
    case ColliderType::kBox:
      shape = fmt::format("box centre {} size {} rotation {} deg", vec3_text(c.center),
                          vec3_text(c.size), vec3_text(c.rotation));
      break;
    case ColliderType::kMesh:
      shape = fmt::format("mesh {} x {} at {} rotation {} deg", c.mesh, c.scale,
                          vec3_text(c.center), vec3_text(c.rotation));
      break;
  }
  std::string motion;
  if (!c.motion.keyframes.empty())
    motion = fmt::format(", {} keyframes", c.motion.keyframes.size());
  else if (c.motion.moves())
    motion =
        fmt::format(", moving {} m/s, turning {} rad/s from {} s", vec3_text(c.motion.velocity),
                    vec3_text(c.motion.angular_velocity), c.motion.start);
  fmt::print("collider:    {}, friction {} (static {}), thickness {} m{}\n", shape, c.friction,
             c.static_friction, c.thickness, motion);
}

// Contact, tearing and scripted cuts.
void print_contact(const Settings& s) {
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
}

struct InfoOptions {
  std::string scene;
  std::vector<std::string> sets;
};

int info(const InfoOptions& o) {
  const Settings s = load_scene(o.scene, cli::parse_overrides(o.sets));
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
  fmt::print("solver:      {}, dt = {:.6g} s ({} fps x {} substeps{})\n", s.simulation.solver,
             sim.dt(), s.simulation.fps, sim.settings().simulation.substeps,
             s.simulation.auto_substeps() ? ", chosen by the solver: substeps = \"auto\"" : "");
  fmt::print("frames:      {} ({} s)\n", s.simulation.frame_count(), s.simulation.duration);
  fmt::print("pinned:      {} particles\n", sim.kinematics().pinned.size());
  for (const ColliderSettings& c : s.colliders) print_collider(c);
  print_contact(s);
  return 0;
}

CLI::App* add_run(CLI::App& app, cli::RunOptions& run_opts) {
  CLI::App* run_cmd = app.add_subcommand("run", "run a scene and write OBJ frames and stats.csv");
  run_cmd->add_option("scene", run_opts.scene, "scene file or built-in name (default: drape)");
  run_cmd->add_option("--out,-o", run_opts.out,
                      "output folder (default: [output] dir or out/<scene>)");
  run_cmd->add_option("--frames,-n", run_opts.frames, "number of frames (default: duration x fps)")
      ->check(CLI::PositiveNumber);
  run_cmd->add_option("--set,-s", run_opts.sets,
                      "override a scene key: key.path=value (repeatable)");
  run_cmd->add_flag("--force,-f", run_opts.force,
                    fmt::format("replace drape's outputs in a non-empty folder ({}), nothing else",
                                cli::output_list(cli::kRunOutputs)));
  run_cmd->add_flag("--quiet,-q", run_opts.quiet, "no progress bar and no summary");
  run_cmd->add_flag("--render,-r", run_opts.render,
                    "also render every written frame to render/frame_NNNN.png and, with "
                    "ffmpeg, video.mp4");
  run_cmd
      ->add_option("--checkpoint-every", run_opts.checkpoint_every,
                   "write checkpoint.bin every K frames, for --resume (0: never; default 30)")
      ->check(CLI::NonNegativeNumber);
  run_cmd->add_option("--format", run_opts.formats,
                      "formats to write, comma-separated: obj, pc2, mdd, glb, usda (default: "
                      "[output] formats, or obj)");
  run_cmd->add_option("--resume", run_opts.resume,
                      "continue the killed run in DIR from its last checkpoint (nothing else may "
                      "be given)");
  return run_cmd;
}

CLI::App* add_render(CLI::App& app, cli::RenderOptions& render_opts) {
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
  return render_cmd;
}

CLI::App* add_view(CLI::App& app, cli::ViewOptions& view_opts) {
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
  return view_cmd;
}

CLI::App* add_info(CLI::App& app, InfoOptions& info_opts) {
  CLI::App* info_cmd =
      app.add_subcommand("info", "print a scene's particles, springs, dt and mass");
  info_cmd->add_option("scene", info_opts.scene, "scene file or built-in name")->required();
  info_cmd->add_option("--set,-s", info_opts.sets, "override a scene key: key.path=value");
  return info_cmd;
}

CLI::App* add_bench(CLI::App& app, cli::BenchOptions& bench_opts) {
  CLI::App* bench_cmd = app.add_subcommand("bench", "time the step loop");
  bench_cmd->add_option("--scene", bench_opts.scene,
                        "scene to time (default: report, the report's model)");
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
  bench_cmd->add_flag("--scaling", bench_opts.scaling,
                      "the peer scene at growing grids with each large-step solver, and the "
                      "fitted exponent of ms/frame against the particles");
  bench_cmd->add_option("--grids", bench_opts.grids, "grids for --scaling (default 64,128,256)")
      ->delimiter(',')
      ->check(CLI::Range(4, 2048));
  bench_cmd->add_option("--repeats", bench_opts.repeats, "repeats (the median is printed)")
      ->check(CLI::PositiveNumber);
  bench_cmd->add_option("--set,-s", bench_opts.sets,
                        "override a scene key: key.path=value (e.g. collision.self=true)");
  return bench_cmd;
}

constexpr const char* kRampHelp =
    "periods of the overhang's first bending mode over which gravity grows to g before the "
    "specimen settles (default 30; 0 drops it)";

// `lab validate`: the drape test against the published sets.
CLI::App* add_validate(CLI::App& lab_cmd, cli::ValidateOptions& o) {
  CLI::App* cmd = lab_cmd.add_subcommand(
      "validate", "the Cusick test on published fabrics (materials/validation/), against their DC");
  cmd->add_option("files", o.files,
                  "validation set files (default: the built-in materials/validation/*.toml)");
  cmd->add_option("--seeds", o.seeds, "seeds 1..N per fabric (default 3)")
      ->check(CLI::Range(1, 1000));
  cmd->add_option("--edge", o.edge, "mesh spacing in metres (default 0.0075)")
      ->check(CLI::Range(0.001, 0.05));
  cmd->add_option("--ramp", o.ramp, kRampHelp)->check(CLI::Range(0.0, 1000.0));
  cmd->add_option("--set,-s", o.sets,
                  "override a key of every generated scene, after the fabric's values");
  cmd->add_option("--only", o.only, "run only the fabrics whose name or set name contains NAME");
  cmd->add_option("--jobs,-j", o.jobs, "cases run side by side (default: the hardware threads)")
      ->check(CLI::Range(1, 256));
  cmd->add_option("--out,-o", o.out,
                  "folder for validation.csv and .png (default out/lab-validate)");
  cmd->add_flag(
      "--force,-f", o.force,
      fmt::format("replace the command's outputs in a non-empty folder ({}), nothing else",
                  cli::output_list(cli::kLabValidateOutputs)));
  return cmd;
}

// `lab` and its three commands; returns them.
std::tuple<CLI::App*, CLI::App*, CLI::App*> add_lab(CLI::App& app,
                                                    cli::CantileverOptions& cantilever_opts,
                                                    cli::DrapeOptions& drape_opts,
                                                    cli::ValidateOptions& validate_opts) {
  CLI::App* lab_cmd = app.add_subcommand("lab", "the textile lab's standard fabric tests");
  lab_cmd->require_subcommand(1);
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
  CLI::App* drape_cmd = lab_cmd->add_subcommand("drape", "Cusick drape test (BS 5058, ISO 9073-9)");
  drape_cmd->add_option("material", drape_opts.material, "library material")->required();
  drape_cmd->add_option("--edge", drape_opts.edge, "mesh spacing in metres (default 0.0075)")
      ->check(CLI::Range(0.001, 0.05));
  drape_cmd->add_option("--ramp", drape_opts.ramp, kRampHelp)->check(CLI::Range(0.0, 1000.0));
  drape_cmd->add_option("--out,-o", drape_opts.out,
                        "folder for the shadow PNG and final OBJ (default out/lab-drape-MATERIAL)");
  drape_cmd->add_flag("--force,-f", drape_opts.force,
                      fmt::format("replace the test's outputs in a non-empty folder ({}), "
                                  "nothing else",
                                  cli::output_list(cli::kLabDrapeOutputs)));
  drape_cmd->add_option("--set,-s", drape_opts.sets,
                        "override a key of the generated scene: key.path=value");
  drape_cmd
      ->add_option("--seed", drape_opts.seed,
                   "seed of the specimen's waviness, 0 = flat (default 0; README, lab drape)")
      ->check(CLI::NonNegativeNumber);
  drape_cmd
      ->add_option("--seeds", drape_opts.seeds,
                   "run seeds 1..N and print DC and nodes per seed with their mean and spread")
      ->check(CLI::Range(1, 1000))
      ->excludes("--seed");
  return {cantilever_cmd, drape_cmd, add_validate(*lab_cmd, validate_opts)};
}

// Every subcommand's options, filled in as CLI11 parses, and the subcommand they belong to.
struct Commands {
  cli::RunOptions run;
  cli::RenderOptions render;
  cli::ViewOptions view;
  InfoOptions info;
  cli::BenchOptions bench;
  cli::CantileverOptions cantilever;
  cli::DrapeOptions drape;
  cli::ValidateOptions validate;
  cli::ExportOptions export_;
  CLI::App* export_cmd = nullptr;
  CLI::App* sweep_cmd = nullptr;
  CLI::App *run_cmd = nullptr, *render_cmd = nullptr, *view_cmd = nullptr, *scenes_cmd = nullptr,
           *info_cmd = nullptr, *bench_cmd = nullptr, *materials_cmd = nullptr,
           *cantilever_cmd = nullptr, *drape_cmd = nullptr, *validate_cmd = nullptr;
};

// In the order `drape --help` lists them.
void add_commands(CLI::App& app, Commands& c) {
  c.run_cmd = add_run(app, c.run);
  c.render_cmd = add_render(app, c.render);
  c.view_cmd = add_view(app, c.view);
  c.export_cmd = cli::add_export(app, c.export_);
  c.scenes_cmd = app.add_subcommand("scenes", "list the built-in scenes");
  c.info_cmd = add_info(app, c.info);
  c.bench_cmd = add_bench(app, c.bench);
  c.materials_cmd = app.add_subcommand("materials", "list the material library");
  std::tie(c.cantilever_cmd, c.drape_cmd, c.validate_cmd) =
      add_lab(app, c.cantilever, c.drape, c.validate);
  // Every argument (--help too) goes to the Python runner: drape sweep SWEEP.toml --out DIR.
  c.sweep_cmd = app.add_subcommand("sweep",
                                   "run a sweep file's cases on Dask (python3 -m "
                                   "drape.sweep; see its --help)");
  c.sweep_cmd->prefix_command();
  c.sweep_cmd->allow_extras();
  c.sweep_cmd->set_help_flag();
}

int run_command(const Commands& c) {
  if (*c.run_cmd) return cli::run(c.run);
  if (*c.render_cmd) return cli::render_folder(c.render);
  if (*c.view_cmd) return cli::view(c.view);
  if (*c.export_cmd) return cli::export_run(c.export_);
  if (*c.scenes_cmd) return list_scenes();
  if (*c.info_cmd) return info(c.info);
  if (*c.bench_cmd) return cli::bench(c.bench);
  if (*c.materials_cmd) return cli::list_materials();
  if (*c.cantilever_cmd) return cli::lab_cantilever(c.cantilever);
  if (*c.drape_cmd) return cli::lab_drape(c.drape);
  if (*c.validate_cmd) return cli::lab_validate(c.validate);
  if (*c.sweep_cmd) return cli::sweep(c.sweep_cmd->remaining());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"drape: a cloth simulator"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "drape 0.1.0");
  Commands commands;
  add_commands(app, commands);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : cli::exit_code(ErrorKind::kInput);
  }
  try {
    return run_command(commands);
  } catch (const Error& e) {
    fmt::print(stderr, "drape: error: {}\n", e.what());
    return cli::exit_code(e.kind());
  } catch (const std::exception& e) {
    fmt::print(stderr, "drape: error: {}\n", e.what());
    return 1;
  }
}
