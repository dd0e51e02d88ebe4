// The step allocates nothing: every array it writes is sized when the simulation is built
// (and again after a tear re-bakes the model). Counted by replacing the global operator new,
// which only the release build does (the sanitizers replace it themselves).
#include "helpers.h"

#include <gtest/gtest.h>
#include <atomic>
#include <cstdlib>
#include <new>

#ifndef DRAPE_SANITIZED
namespace {
std::atomic<long> g_allocations{0};
std::atomic<bool> g_counting{false};
}  // namespace

void* operator new(std::size_t size) {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1);
  if (void* p = std::malloc(size ? size : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
#endif

namespace drape::test {
namespace {

TEST(Allocation, StepsAllocateNothingWithEverySolver) {
#ifdef DRAPE_SANITIZED
  GTEST_SKIP() << "the sanitizers own operator new";
#else
  for (const std::string& solver : solver_names()) {
    if (solver == "explicit-euler") continue;  // blows up on contact; same passes as the others
    std::vector<Override> o = {
        {"cloth.grid", "[24, 24]"}, {"simulation.threads", "2"}, {"simulation.solver", solver}};
    if (solver == "xpbd") o.push_back({"simulation.substeps", "20"});
    if (solver == "implicit-euler") o.push_back({"simulation.substeps", "2"});
    Simulation sim(load_scene("report", o));
    sim.advance_frame();  // first touch: whatever is sized lazily
    g_allocations = 0;
    g_counting = true;
    for (int i = 0; i < 40; ++i) sim.step();
    g_counting = false;
    EXPECT_EQ(g_allocations.load(), 0) << solver;
  }
  // The counter sees allocations: a copy of a state makes its arrays.
  Simulation sim(load_scene("report", {{"cloth.grid", "[8, 8]"}}));
  g_counting = true;
  const State copy = sim.state();
  g_counting = false;
  EXPECT_GT(g_allocations.load(), 5);
  EXPECT_EQ(copy.x.size(), 64u);
#endif
}

}  // namespace
}  // namespace drape::test
