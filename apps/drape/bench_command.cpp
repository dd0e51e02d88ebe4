#include "bench_command.h"

#include "command.h"

#include <drape/drape.h>

#include <fmt/format.h>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>

namespace drape::cli {

namespace {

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
    const std::string its =
        find_solver(c.solver)->iterations == SolverIterations::kConjugateGradient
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
  if (o.scaling) return bench_scaling(o);
  Settings base = load_scene(o.scene);
  std::vector<Override> sets;
  if (base.cloth.is_grid()) {
    sets.push_back({"cloth.grid", fmt::format("[{}, {}]", o.grid, o.grid)});
    const int substeps = o.substeps > 0 ? o.substeps : substeps_for_grid(base, o.grid);
    sets.push_back({"simulation.substeps", substeps > 0 ? std::to_string(substeps) : "auto"});
  }
  if (!o.solver.empty()) sets.push_back({"simulation.solver", o.solver});
  if (o.threads > 0) sets.push_back({"simulation.threads", std::to_string(o.threads)});
  for (const std::string& text : o.sets) sets.push_back(parse_override(text));
  const Settings s = Simulation(load_scene(o.scene, sets)).settings();  // "auto" resolved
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

void add_bench_command(CLI::App& parent) {
  const auto o = std::make_shared<BenchOptions>();
  CLI::App* cmd = parent.add_subcommand("bench", "time the step loop");
  cmd->add_option("--scene", o->scene, "scene to time (default: report, the report's model)");
  cmd->add_option("--grid", o->grid, "grid size N (N x N particles)")->check(CLI::Range(2, 4096));
  cmd->add_option("--solver", o->solver, "solver name");
  cmd->add_option("--frames", o->frames, "timed frames per repeat")->check(at_least(1));
  cmd->add_option("--threads", o->threads, "worker threads (default: all cores)")
      ->check(CLI::Range(1, 256));
  cmd->add_option("--substeps", o->substeps,
                  "substeps per frame (default: the scene's, scaled with the grid)")
      ->check(at_least(1));
  cmd->add_flag("--compare", o->compare,
                "run every solver to t = 1 s against a small-step reference and print a table");
  cmd->add_flag("--scaling", o->scaling,
                "the peer scene at growing grids with each large-step solver, and the "
                "fitted exponent of ms/frame against the particles");
  cmd->add_option("--grids", o->grids, "grids for --scaling (default 64,128,256)")
      ->delimiter(',')
      ->check(CLI::Range(4, 2048));
  cmd->add_option("--repeats", o->repeats, "repeats (the median is printed)")->check(at_least(1));
  cmd->add_option("--set,-s", o->sets,
                  "override a scene key: key.path=value (e.g. collision.self=true)");
  run_on_parse(*cmd, [o] { return bench(*o); });
}

}  // namespace drape::cli
