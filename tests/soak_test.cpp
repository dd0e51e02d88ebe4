// Soak: a long run of a small scene that exercises the passes that allocate when the mesh
// changes (progressive tearing re-bakes the model, self-collision rebuilds its candidates, a
// moving collider) and checks that memory stays flat once warmed up and that the run stays
// finite.
#include "helpers.h"

#include <gtest/gtest.h>
#include <unistd.h>
#include <cmath>
#include <cstdio>
#include <fstream>

namespace drape::test {
namespace {

// Resident set size in bytes (/proc/self/statm: size, resident, ... in pages).
double resident_bytes() {
  std::ifstream statm("/proc/self/statm");
  long size = 0, resident = 0;
  statm >> size >> resident;
  return double(resident) * double(::sysconf(_SC_PAGESIZE));
}

bool state_finite(const State& s) {
  for (std::size_t i = 0; i < s.x.size(); ++i)
    if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i]) || !std::isfinite(s.z[i]) ||
        !std::isfinite(s.vx[i]) || !std::isfinite(s.vy[i]) || !std::isfinite(s.vz[i]))
      return false;
  return true;
}

// A vertical 12 x 12 sheet held along its top edge and pulled down by its bottom edge until it
// tears (progressively), with self-collision on, while a sphere moves through it.
constexpr const char* kSoakScene = R"(
[simulation]
fps = 60
substeps = 20
threads = 1
[cloth]
grid = [12, 12]
size = [1.0, 1.0]
center = [0.0, 1.5, 0.0]
u_axis = [1.0, 0.0, 0.0]
v_axis = [0.0, -1.0, 0.0]
[material]
drag = 0.1
[[pin]]
select = "edge:top"
[[motion]]
select = "edge:bottom"
direction = [0.0, -1.0, 0.0]
speed = 0.03
start = 0.2
end = 20.0
[tearing]
strength = 50.0
crack_speed = 0.5
[collision]
self = true
[[collider]]
type = "sphere"
center = [0.0, 1.4, -0.5]
radius = 0.15
velocity = [0.0, 0.0, 0.1]
)";

TEST(Soak, LongTearingRunKeepsMemoryFlatAndStaysFinite) {
  // 20 000 steps (1 000 frames of 20): about 2.5 s in release, a few times that under the
  // sanitizers.
  const int steps = 20000;
  const int warm_up = 5000;
  Simulation sim(load_scene_text(kSoakScene, "soak.toml", "soak", ""));
  const int substeps = sim.resolved().substeps;
  double rss_warm = 0.0;
  std::size_t tears_warm = 0;
  for (int step = 0; step < steps; step += substeps) {
    sim.advance_frame();  // throws Error(kBlowUp) on a NaN or runaway energy
    if (step + substeps == warm_up) {
      rss_warm = resident_bytes();
      tears_warm = sim.tears().size();
    }
  }
  const double rss_end = resident_bytes();
  const FrameStats stats = sim.stats();
  const double growth_mib = (rss_end - rss_warm) / (1024.0 * 1024.0);
  std::printf(
      "soak: %d steps, %zu edges torn (%zu after step %d), %zu pieces; RSS %.2f MiB at "
      "step %d, %.2f MiB at step %d (%+.2f MiB)\n",
      steps, sim.tears().size(), sim.tears().size() - tears_warm, warm_up, stats.pieces,
      rss_warm / (1024.0 * 1024.0), warm_up, rss_end / (1024.0 * 1024.0), steps, growth_mib);

  EXPECT_TRUE(state_finite(sim.state()));
  EXPECT_TRUE(std::isfinite(stats.total));
  EXPECT_GT(sim.tears().size(), 10u);  // it did tear, and re-baked the model
  ASSERT_GT(rss_warm, 0.0);
  // Under AddressSanitizer freed blocks sit in a quarantine (and its allocator keeps its own
  // pools), so RSS grows with every re-bake whether or not memory leaks; LeakSanitizer checks
  // leaks in that build instead, and the check is the release build's.
  if (!kSanitized) {
    EXPECT_LT(growth_mib, 2.0);
  }
}

}  // namespace
}  // namespace drape::test
