// `drape bench --scaling`: the peer scene (scenes/peer.toml: 1 m cloth, two corners pinned, over
// a sphere) at growing grids with each large-step solver, and the cost exponent of ms/frame
// against the particle count.
#include "bench_command.h"

#include <drape/drape.h>

#include <fmt/format.h>
#include <sys/resource.h>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>
#include <vector>

namespace drape::cli {

namespace {

// A solver at the settings that hold the structural strain within 2 % with nothing inside the
// sphere on the peer scene (bench/results/peer-dev-2core.md), as functions of the grid n.
struct ScalingCase {
  std::string solver;
  std::vector<Override> (*settings)(int n);
};

// XPBD: inextensible with tethers, one sweep a step, the steps growing with the grid (a sweep
// carries a correction about one edge).
std::vector<Override> xpbd_settings(int n) {
  return {{"simulation.solver", "xpbd"},
          {"material.stretch", "inf"},
          {"simulation.tethers", "true"},
          {"simulation.iterations", "1"},
          {"simulation.substeps", std::to_string(std::lround(60.0 * n / 70.0))}};
}

// Implicit Euler: the stretch modulus grows with the grid (the strain peaks at the pinned
// corners, where a finite stiffness meets a point load), the step shrinking as 1 / n past 64.
std::vector<Override> implicit_settings(int n) {
  return {{"simulation.solver", "implicit-euler"},
          {"material.stretch", std::to_string(10000 * ((n + 69) / 70))},
          {"simulation.cg_tolerance", "1e-3"},
          {"simulation.substeps", std::to_string(std::max(1, n / 64))}};
}

// Projective: one step a frame, twice implicit Euler's stretch (its 10 iterations leave 2.3-2.9 %
// strain at 128^2 on implicit Euler's, 1.7 % on this; 20 iterations do not do better).
std::vector<Override> projective_settings(int n) {
  return {{"simulation.solver", "projective"},
          {"material.stretch", std::to_string(20000 * ((n + 69) / 70))},
          {"simulation.substeps", "1"}};
}

const ScalingCase kCases[] = {{"xpbd", xpbd_settings},
                              {"implicit-euler", implicit_settings},
                              {"projective", projective_settings}};

struct ScalingRow {
  int grid = 0;
  std::size_t particles = 0;
  std::string steps;  // "substeps x iterations"
  double ms = 0.0, max_strain = 0.0;
  std::size_t inside = 0;
  double peak_mib = 0.0;
  bool blew_up = false;
};

double peak_mib() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return double(usage.ru_maxrss) / 1024.0;  // kB on Linux
}

ScalingRow scaling_run(const BenchOptions& o, int n, const ScalingCase& c) {
  std::vector<Override> sets = c.settings(n);
  sets.push_back({"cloth.grid", fmt::format("[{}, {}]", n, n)});
  if (o.threads > 0) sets.push_back({"simulation.threads", std::to_string(o.threads)});
  for (const std::string& text : o.sets) sets.push_back(parse_override(text));
  ScalingRow row;
  row.grid = n;
  Simulation sim(load_scene("peer", sets));
  const int substeps = sim.resolved().substeps;
  row.particles = sim.model().particle_count;
  long long iterations = 0;
  double ms = 0.0;
  try {
    for (int f = 0; f < o.frames; ++f) {
      const auto begin = std::chrono::steady_clock::now();
      sim.advance_frame();
      ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - begin)
                .count();
      iterations += sim.stats().solver_iterations;
    }
  } catch (const Error& e) {
    if (e.kind() != ErrorKind::kBlowUp) throw;
    row.blew_up = true;
  }
  row.ms = ms / o.frames;
  const FrameStats last = sim.stats();
  row.max_strain = last.max_strain;
  row.inside = last.collider_penetrations;
  // The iterative solvers' mean iterations a step (CG, or the projective solver's, which
  // stops early when converged); XPBD's sweeps are fixed.
  const long long mean = iterations / std::max(1LL, (long long)o.frames * substeps);
  const SolverIterations counts = find_solver(sim.settings().simulation.solver)->iterations;
  row.steps = counts == SolverIterations::kConjugateGradient
                  ? fmt::format("{} x CG {}", substeps, mean)
              : counts == SolverIterations::kLocalGlobal
                  ? fmt::format("{} x {}", substeps, mean)
                  : fmt::format("{} x {}", substeps, sim.settings().simulation.iterations);
  row.peak_mib = peak_mib();
  return row;
}

// Least squares slope of log(ms) against log(particles).
double fitted_exponent(const std::vector<ScalingRow>& rows) {
  double sx = 0.0, sy = 0.0, sxx = 0.0, sxy = 0.0;
  int k = 0;
  for (const ScalingRow& r : rows) {
    if (r.blew_up || r.ms <= 0.0) continue;
    const double x = std::log(double(r.particles)), y = std::log(r.ms);
    sx += x, sy += y, sxx += x * x, sxy += x * y, ++k;
  }
  if (k < 2) return NAN;
  return (k * sxy - sx * sy) / (k * sxx - sx * sx);
}

}  // namespace

int bench_scaling(const BenchOptions& o) {
  fmt::print(
      "peer scene (scenes/peer.toml), {} frames at 60 Hz from rest; ms/frame over all the "
      "frames; max strain and particles inside the sphere at the end; peak memory is the "
      "process's peak resident set so far\n\n",
      o.frames);
  fmt::print(
      "| grid | solver | steps x iterations | ms/frame | max strain | inside | peak memory |\n");
  fmt::print("|---|---|---|---|---|---|---|\n");
  std::vector<std::vector<ScalingRow>> rows(std::size(kCases));
  for (int n : o.grids) {
    for (std::size_t c = 0; c < std::size(kCases); ++c) {
      if (!o.solver.empty() && o.solver != kCases[c].solver) continue;
      const ScalingRow r = scaling_run(o, n, kCases[c]);
      rows[c].push_back(r);
      fmt::print("| {}² | {} | {} | {} | {} | {} | {:.0f} MiB |\n", n, kCases[c].solver, r.steps,
                 r.blew_up ? "blew up" : fmt::format("{:.1f}", r.ms),
                 fmt::format("{:.4f}", r.max_strain), r.inside, r.peak_mib);
      std::fflush(stdout);
    }
  }
  fmt::print("\n");
  for (std::size_t c = 0; c < std::size(kCases); ++c)
    if (rows[c].size() >= 2)
      fmt::print("{}: ms/frame ~ particles^{:.3f} (least squares on log-log, {} grids)\n",
                 kCases[c].solver, fitted_exponent(rows[c]), rows[c].size());
  return 0;
}

}  // namespace drape::cli
