// Google Benchmark: one frame of the built-in report scene (drape without self-collision) at
// several grid sizes, per solver. Substeps grow with the grid so the explicit integrators stay
// stable (dt ~ spacing).
#include <drape/drape.h>

#include <benchmark/benchmark.h>
#include <cmath>
#include <string>

namespace {

drape::Settings scene(int n, const std::string& solver) {
  const int substeps = drape::substeps_for_grid(drape::load_scene("report"), n);
  return drape::load_scene("report",
                           {{"cloth.grid", "[" + std::to_string(n) + "," + std::to_string(n) + "]"},
                            {"simulation.substeps", std::to_string(substeps)},
                            {"simulation.solver", "\"" + solver + "\""}});
}

void BM_DrapeFrame(benchmark::State& st, const std::string& solver) {
  const int n = int(st.range(0));
  drape::Simulation sim(scene(n, solver));
  sim.advance_frame();  // warm-up
  for (auto _ : st) sim.advance_frame();
  st.counters["particles"] = double(sim.model().particle_count);
  st.counters["particle_steps/s"] =
      benchmark::Counter(double(sim.model().particle_count) * sim.resolved().substeps,
                         benchmark::Counter::kIsIterationInvariantRate);
}

}  // namespace

BENCHMARK_CAPTURE(BM_DrapeFrame, symplectic_euler, std::string("symplectic-euler"))
    ->Arg(35)
    ->Arg(70)
    ->Arg(140)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_DrapeFrame, verlet, std::string("verlet"))
    ->Arg(70)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
