// `drape run`: the scene stepped frame by frame, each frame written as it is done (OBJ,
// pictures, stats.csv, reactions.csv, tears.csv), a checkpoint every K frames; `--resume DIR`
// rebuilds the run from DIR/run.toml, takes DIR/checkpoint.bin and goes on, so that the folder ends
// as an uninterrupted run's would (tested by killing a run and comparing every file).
#include "run_command.h"

#include <drape/drape.h>

#include "command.h"
#include "export_command.h"
#include "output_folder.h"
#include "progress.h"
#include "render_command.h"

#include <fmt/format.h>
#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace fs = std::filesystem;

namespace drape::cli {

namespace {

struct RunOptions {
  std::string scene = kDefaultScene;
  std::string out;
  int frames = 0;
  std::vector<std::string> sets;
  bool force = false;
  bool quiet = false;
  bool render = false;        // every written frame as a picture, and a video
  int checkpoint_every = -1;  // frames between checkpoints, 0 = none, -1 = not given (30)
  std::string resume;         // a run folder to continue
  std::string formats;        // --format: "obj,pc2,glb" (becomes --set output.formats=...)
};

constexpr const char* kCheckpoint = "checkpoint.bin";
constexpr int kDefaultCheckpointEvery = 30;

// What a checkpoint must match: the scene and its overrides, as run.toml records them, and what
// they said when the run started (Settings::fingerprint).
std::string run_identity(const std::string& scene, const std::vector<std::string>& sets,
                         const Settings& settings) {
  std::string id = scene;
  for (const std::string& s : sets) id += " --set " + s;
  return id + " (content " + settings.fingerprint + ")";
}

fs::path output_dir(const RunOptions& o, const Settings& settings) {
  return !o.out.empty()                 ? fs::path(o.out)
         : !settings.output.dir.empty() ? fs::path(settings.output.dir)
                                        : fs::path("out") / settings.name;
}

// run.toml: what `drape render` needs to rebuild the run's scene later.
void write_record(const RunOptions& o, const Settings& settings, int frames, const fs::path& dir) {
  RunRecord record;
  record.scene = settings.base_dir.empty() ? o.scene : fs::absolute(o.scene).string();
  record.sets = o.sets;
  record.frames = frames;
  record.every = settings.output.every;
  record.fps = settings.simulation.fps;
  record.fingerprint = settings.fingerprint;
  record.render = o.render;
  record.checkpoint_every = o.checkpoint_every;
  write_run_record((dir / "run.toml").string(), record);
}

bool logs_tears(const Settings& settings) {
  return settings.tearing.enabled || !settings.cuts.empty();
}

// The files a run writes frame by frame: OBJ frames, pictures, stats.csv, reactions.csv and
// tears.csv. A resumed run (`resumed_at` >= 0) keeps the CSV rows up to its checkpoint's frame.
class FrameWriter {
 public:
  FrameWriter(const RunOptions& o, const Settings& settings, const Simulation& sim,
              const fs::path& dir, int resumed_at = -1)
      : sim_(sim),
        dir_(dir),
        obj_(settings.output.obj),
        every_(settings.output.every),
        pictures_(o.render ? pictures(settings, sim, dir, resumed_at >= 0) : nullptr),
        stats_(resumed_at < 0 ? StatsWriter((dir / "stats.csv").string())
                              : StatsWriter((dir / "stats.csv").string(), resumed_at)),
        reactions_(resumed_at < 0
                       ? ReactionsWriter((dir / "reactions.csv").string(), sim.reaction_names())
                       : ReactionsWriter((dir / "reactions.csv").string(), sim.reaction_names(),
                                         resumed_at)),
        tears_(!logs_tears(settings) ? nullptr
               : resumed_at < 0      ? std::make_unique<TearWriter>((dir / "tears.csv").string())
                                     : std::make_unique<TearWriter>((dir / "tears.csv").string(),
                                                               resumed_at, sim.tears().size())),
        caches_(make_run_caches(settings, dir, ground_half_size(positions(sim)))) {
    if (caches_ && resumed_at >= 0 && !caches_->writer.resume(resumed_at / every_))
      throw Error(ErrorKind::kInput,
                  fmt::format("{}: the caches' spool (cloth.spool.part) is missing or shorter "
                              "than the checkpoint, so {} cannot be continued; run again, or "
                              "write them later from the OBJ frames with `drape export`",
                              dir.string(), output_list(settings.output.caches)));
  }

  // Writes frame f and returns its statistics (computed once: they cost a pass over springs).
  FrameStats write(int f) {
    if (obj_ && f % every_ == 0)
      write_obj((dir_ / frame_file_name(f)).string(), sim_.model(), sim_.state());
    if (caches_ && f % every_ == 0) {
      const double t = sim_.state().time;
      caches_->writer.add_frame(t, sim_.model(), sim_.state(), caches_->colliders.at(t));
    }
    if (pictures_ && f % every_ == 0)
      write_png_rgb((dir_ / "render" / picture_file_name(f)).string(), pictures_->render(sim_));
    const FrameStats frame_stats = sim_.stats();
    stats_.write(frame_stats);
    reactions_.write(frame_stats.frame, frame_stats.time, sim_.reactions());
    if (tears_) tears_->write(sim_.tears());
    return frame_stats;
  }
  bool has_pictures() const { return pictures_ != nullptr; }
  // Before a checkpoint: what the caches hold so far on disk.
  void flush_caches() {
    if (caches_) caches_->writer.flush();
  }
  // The caches' files from the frames written so far (none without [output] formats).
  std::vector<std::string> finish_caches() {
    return caches_ ? caches_->writer.finish() : std::vector<std::string>{};
  }

 private:
  static std::vector<Vec3> positions(const Simulation& sim) {  // at rest
    std::vector<Vec3> p;
    for (std::size_t i = 0; i < sim.model().rest_x.size(); ++i)
      p.emplace_back(sim.model().rest_x[i], sim.model().rest_y[i], sim.model().rest_z[i]);
    return p;
  }
  // A resumed run keeps the pictures of the frames before its checkpoint.
  static std::unique_ptr<cli::FrameRenderer> pictures(const Settings& settings,
                                                      const Simulation& sim, const fs::path& dir,
                                                      bool resumed) {
    if (!resumed) cli::prepare_pictures(dir / "render");
    return std::make_unique<cli::FrameRenderer>(settings, sim, settings.render.width,
                                                settings.render.height);
  }

  const Simulation& sim_;
  fs::path dir_;
  bool obj_;
  int every_;
  std::unique_ptr<cli::FrameRenderer> pictures_;
  StatsWriter stats_;
  ReactionsWriter reactions_;
  std::unique_ptr<TearWriter> tears_;
  std::unique_ptr<RunCaches> caches_;
};

// What the summary reports over all the frames stepped.
struct RunTotals {
  double step_ms = 0.0;
  int done = 0;  // frames complete
  std::size_t worst_penetrations = 0, worst_intersections = 0;
  int unconverged = 0;  // frames whose linear solve stopped at its iteration cap
};

// Once a run, at the first frame whose linear solve stopped at its cap: the step was not solved
// to cg_tolerance, so the motion is damped or wrong (a stiff strip creeps instead of settling).
void warn_unconverged(const Simulation& sim, const FrameStats& stats, int frame) {
  const SimulationSettings& s = sim.settings().simulation;
  fmt::print(stderr,
             "drape: warning: frame {}: {}'s conjugate gradients stopped at the cap of {} "
             "iterations before reaching cg_tolerance = {:.3g} (relative residual {:.3g} at the "
             "frame's last step); the step is not solved and the motion is off. Raise the cap "
             "(--set "
             "simulation.cg_max_iterations={}), take more substeps (--set "
             "simulation.substeps={}) or use a softer stretch. stats.csv's solver_converged "
             "column marks each such frame with 0.\n",
             frame, s.solver, s.cg_max_iterations, s.cg_tolerance, stats.solver_residual,
             4 * s.cg_max_iterations, 2 * sim.resolved().substeps);
}

// Frames first .. frames, a checkpoint after every `every`-th (once the frame is written).
void step_frames(Simulation& sim, int first, int frames, FrameWriter& writer,
                 cli::Progress& progress, RunTotals& totals, int every, const fs::path& dir,
                 const std::string& identity) {
  for (int f = first; f <= frames; ++f) {
    sim.advance_frame();
    const FrameStats stats = writer.write(f);
    totals.done = f;  // its files are written, whatever happens to the checkpoint
    if (every > 0 && f % every == 0 && f < frames) {
      writer.flush_caches();
      sim.write_checkpoint((dir / kCheckpoint).string(), identity);
    }
    totals.step_ms += stats.step_ms;
    totals.worst_penetrations = std::max(totals.worst_penetrations, stats.collider_penetrations);
    totals.worst_intersections = std::max(totals.worst_intersections, stats.self_intersections);
    if (!stats.solver_converged && totals.unconverged++ == 0) warn_unconverged(sim, stats, f);
    progress.update(f);
  }
}

void print_summary(const Settings& settings, const Simulation& sim, const FrameStats& last,
                   const RunTotals& totals, int frames, double wall, const fs::path& dir,
                   bool pictures, bool video) {
  const bool tearing = logs_tears(settings);
  fmt::print("  frames:          {} ({:.3g} s simulated)\n", frames, last.time);
  fmt::print("  wall time:       {:.2f} s ({:.2f} ms/frame stepping, {:.2f} ms/frame in all)\n",
             wall, totals.step_ms / frames, 1e3 * wall / frames);
  fmt::print("  broken springs:  {}\n", last.broken_springs);
  if (tearing)
    fmt::print("  edges torn:      {} ({} piece{})\n", sim.tears().size(), last.pieces,
               last.pieces == 1 ? "" : "s");
  fmt::print("  penetrations:    {} at the end, {} at worst (particles inside a collider)\n",
             last.collider_penetrations, totals.worst_penetrations);
  fmt::print("  self-intersect.: {} at the end, {} at worst (crossing triangle pairs{})\n",
             last.self_intersections, totals.worst_intersections,
             settings.collision.self ? "" : "; self-collision is off");
  fmt::print("  max strain:      {:.4f}\n", last.max_strain);
  if (totals.unconverged > 0)
    fmt::print("  not converged:   {} frame{} (CG at its cap of {} iterations)\n",
               totals.unconverged, totals.unconverged == 1 ? "" : "s",
               settings.simulation.cg_max_iterations);
  fmt::print("  output:          {}/ ({}stats.csv, reactions.csv{}, run.toml{})\n", dir.string(),
             settings.output.obj ? "frame_NNNN.obj, " : "", tearing ? ", tears.csv" : "",
             fs::exists(dir / "preview.png") ? ", preview.png" : "");
  if (pictures)
    fmt::print("  pictures:        {}/render/frame_NNNN.png{}\n", dir.string(),
               video ? fmt::format(", {}/video.mp4", dir.string()) : "");
}

// After the set-up: frames first .. frames stepped and written, then the preview, the video
// and the summary.
int finish_run(const RunOptions& o, const Settings& settings, Simulation& sim, FrameWriter& writer,
               int first, int frames, const fs::path& dir, const std::string& identity) {
  cli::Progress progress(frames, !o.quiet);
  const auto begin = std::chrono::steady_clock::now();
  RunTotals totals;
  totals.done = first - 1;
  try {
    step_frames(sim, first, frames, writer, progress, totals, o.checkpoint_every, dir, identity);
  } catch (const Error& e) {
    progress.finish();
    fmt::print(stderr, "drape: error: {}\n", e.what());
    try {
      writer.finish_caches();             // the frames done stay usable
    } catch (const Error& cache_error) {  // a full disk fails both: say both
      fmt::print(stderr, "drape: error: {}\n", cache_error.what());
    }
    if (totals.done >= 0)
      fmt::print(stderr, "drape: frames 0 to {} are complete in {}\n", totals.done, dir.string());
    return exit_code(e.kind());
  }
  progress.finish();
  const std::vector<std::string> caches = writer.finish_caches();
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
  const FrameStats last = sim.stats();
  cli::write_preview(settings, sim, dir / "preview.png");
  const bool video =
      writer.has_pictures() && frames > 1 &&
      cli::encode_video(dir, double(settings.simulation.fps) / double(settings.output.every));
  if (!o.quiet)
    print_summary(settings, sim, last, totals, std::max(1, frames - first + 1), wall, dir,
                  writer.has_pictures(), video);
  if (!o.quiet && !caches.empty()) fmt::print("  caches:          {}\n", fmt::join(caches, ", "));
  return 0;
}

// Whether the folder holds what its checkpoint at frame `frame` needs: every OBJ frame and
// picture up to it (drape's own, not junk), and the checkpoint's frame where the cloth stands
// now. The CSV files are checked by their writers (CsvFile::Resume) before anything is written.
void check_resumable(const fs::path& dir, const Settings& settings, const RunRecord& record,
                     const Simulation& sim) {
  const int at = sim.frame(), every = settings.output.every;
  const auto refuse = [&](const std::string& file, const std::string& what) {
    throw Error(ErrorKind::kInput,
                fmt::format("{}: {}; the checkpoint is at frame {}, so the folder is not the one "
                            "it was written in (a file was deleted or replaced, or the checkpoint "
                            "comes from another run) and cannot be resumed",
                            (dir / file).string(), what, at));
  };
  const std::string header = "# drape frame: ";
  for (int f = 0; f <= at && settings.output.obj; f += every) {
    std::ifstream in(dir / frame_file_name(f), std::ios::binary);
    std::string line;
    if (!in) refuse(frame_file_name(f), "missing");
    if (!std::getline(in, line) || !line.starts_with(header))
      refuse(frame_file_name(f), "not an OBJ frame drape wrote");
  }
  if (settings.output.obj && at % every == 0) {
    std::vector<Vec3> p;
    std::vector<std::int32_t> triangles;
    read_obj_frame((dir / frame_file_name(at)).string(), p, triangles);
    const State& s = sim.state();
    bool same = p.size() == s.x.size();
    for (std::size_t i = 0; same && i < p.size(); ++i)  // written with 9 significant digits
      same = (Vec3(s.x[i], s.y[i], s.z[i]) - p[i]).norm() <= 1e-7 * (1.0 + p[i].norm());
    if (!same) refuse(frame_file_name(at), "the cloth in it is not where the checkpoint has it");
  }
  for (int f = 0; f <= at && record.render; f += every) {
    const std::string name = "render/" + picture_file_name(f);
    char magic[8] = {};
    std::ifstream in(dir / name, std::ios::binary);
    if (!in) refuse(name, "missing");
    if (!in.read(magic, 8) || std::string_view(magic, 4) != "\x89PNG")
      refuse(name, "not a picture drape wrote");
  }
  CsvFile::check_resumable((dir / "stats.csv").string(), StatsWriter::header(),
                           StatsWriter::resume_rows(at));
  CsvFile::check_resumable((dir / "reactions.csv").string(),
                           ReactionsWriter::header(sim.reaction_names()).c_str(),
                           StatsWriter::resume_rows(at));
  if (logs_tears(settings))
    CsvFile::check_resumable((dir / "tears.csv").string(), TearWriter::header(),
                             TearWriter::resume_rows(at, sim.tears().size()));
}

// `--resume DIR`: the run rebuilt from run.toml (the scene, its overrides, --render and
// --checkpoint-every), the checkpoint taken, the folder checked against it, the rest of the
// frames. The folder is locked from the start, so that two resumes of it cannot mix.
int resume(const RunOptions& o) {
  if (o.scene != kDefaultScene || !o.out.empty() || o.frames > 0 || !o.sets.empty() || o.force ||
      o.render || o.checkpoint_every >= 0)
    throw Error(ErrorKind::kInput,
                "--resume DIR continues the run recorded in DIR/run.toml: give no scene, "
                "--out, --frames, --set, --format, --force, --render or --checkpoint-every with "
                "it");
  const fs::path dir(o.resume);
  const RunRecord record = read_run_record((dir / "run.toml").string());
  const FolderLock lock(dir, false);
  if (!fs::is_regular_file(dir / kCheckpoint))
    throw Error(ErrorKind::kInput,
                fmt::format("{}: no {} to resume from (a run writes one every "
                            "--checkpoint-every frames; this one stopped before its first)",
                            dir.string(), kCheckpoint));
  const Settings settings = load_scene(record.scene, parse_overrides(record.sets));
  if (!record.fingerprint.empty() && record.fingerprint != settings.fingerprint)
    throw Error(
        ErrorKind::kInput,
        fmt::format("{}: the scene is not what it was when this run started ({} and its "
                    "meshes now hash to {}, run.toml records {}): the rest of the run "
                    "would follow the edited scene; undo the edit to resume, or start the "
                    "run again",
                    dir.string(), settings.source, settings.fingerprint, record.fingerprint));
  const std::string identity = run_identity(record.scene, record.sets, settings);
  Simulation sim(settings);
  sim.read_checkpoint((dir / kCheckpoint).string(), identity);
  if (sim.frame() > record.frames)
    throw Error(ErrorKind::kInput,
                fmt::format("{}: its {} is at frame {}, past the {} frames its run.toml records: "
                            "the checkpoint is not this run's",
                            dir.string(), kCheckpoint, sim.frame(), record.frames));
  check_resumable(dir, settings, record, sim);
  if (!o.quiet)
    fmt::print("drape: resuming {} at frame {} of {}\n", dir.string(), sim.frame(), record.frames);
  RunOptions as_run = o;
  as_run.scene = record.scene, as_run.sets = record.sets;
  as_run.render = record.render, as_run.checkpoint_every = record.checkpoint_every;
  FrameWriter writer(as_run, settings, sim, dir, sim.frame());
  return finish_run(as_run, settings, sim, writer, sim.frame() + 1, record.frames, dir, identity);
}

int run(const RunOptions& given) {
  RunOptions o = given;
  if (!o.formats.empty()) o.sets.push_back("output.formats=" + o.formats);  // kept in run.toml
  if (!o.resume.empty()) return resume(o);
  if (o.checkpoint_every < 0) o.checkpoint_every = kDefaultCheckpointEvery;
  Settings settings = load_scene(o.scene, parse_overrides(o.sets));
  const int frames = o.frames > 0 ? o.frames : settings.simulation.frame_count();
  const fs::path dir = output_dir(o, settings);
  Simulation sim(settings);  // validates the model before anything is written
  check_cache_sizes(settings, sim.model().particle_count, frames);
  const FolderLock lock(dir, true);  // before --force removes anything
  prepare_output(dir, o.force, kRunOutputs);
  if (!o.quiet)
    fmt::print("drape: {} ({}), {} particles, {} springs, {} frames at {} fps, dt = {:.3g} s, {}\n",
               settings.name, settings.source, sim.model().particle_count,
               sim.model().springs.size(), frames, settings.simulation.fps, sim.dt(),
               settings.simulation.solver);
  write_record(o, settings, frames, dir);
  FrameWriter writer(o, settings, sim, dir);
  writer.write(0);
  const std::string identity = run_identity(
      settings.base_dir.empty() ? o.scene : fs::absolute(o.scene).string(), o.sets, settings);
  return finish_run(o, settings, sim, writer, 1, frames, dir, identity);
}

}  // namespace

void add_run_command(CLI::App& parent) {
  const auto o = std::make_shared<RunOptions>();
  CLI::App* cmd = parent.add_subcommand("run", "run a scene and write OBJ frames and stats.csv");
  cmd->add_option("scene", o->scene, "scene file or built-in name (default: drape)");
  cmd->add_option("--out,-o", o->out, "output folder (default: [output] dir or out/<scene>)");
  cmd->add_option("--frames,-n", o->frames, "number of frames (default: duration x fps)")
      ->check(at_least(1));
  cmd->add_option("--set,-s", o->sets, "override a scene key: key.path=value (repeatable)");
  cmd->add_flag("--force,-f", o->force,
                fmt::format("replace drape's outputs in a non-empty folder ({}), nothing else",
                            output_list(kRunOutputs)));
  cmd->add_flag("--quiet,-q", o->quiet, "no progress bar and no summary");
  cmd->add_flag("--render,-r", o->render,
                "also render every written frame to render/frame_NNNN.png and, with "
                "ffmpeg, video.mp4");
  cmd->add_option("--checkpoint-every", o->checkpoint_every,
                  "write checkpoint.bin every K frames, for --resume (0: never; default 30)")
      ->check(at_least(0));
  cmd->add_option("--format", o->formats,
                  "formats to write, comma-separated: obj, pc2, mdd, glb, usda (default: "
                  "[output] formats, or obj)");
  cmd->add_option("--resume", o->resume,
                  "continue the killed run in DIR from its last checkpoint (nothing else may "
                  "be given)")
      ->check(folder_name());
  run_on_parse(*cmd, [o] { return run(*o); });
}

}  // namespace drape::cli
