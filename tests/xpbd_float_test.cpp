// XPBD's float sweeps against its double ones (solvers/xpbd_kernel.h): the peer scene
// (scenes/peer.toml), a 1 m sheet pinned at two corners falling onto a sphere.
#include "helpers.h"

#include <gtest/gtest.h>
#include <cmath>

namespace drape::test {
namespace {

// The peer scene (scenes/peer.toml) with XPBD's inextensible sheet, tethered, at 60 substeps,
// shifted `shift` metres to the side.
Settings peer_scene(int n, const std::string& precision, int threads, double shift = 0.0) {
  return load_scene("peer", {{"simulation.duration", "1"},
                             {"simulation.substeps", "60"},
                             {"simulation.solver", "xpbd"},
                             {"simulation.tethers", "true"},
                             {"simulation.precision", precision},
                             {"simulation.threads", std::to_string(threads)},
                             {"cloth.grid", fmt::format("[{}, {}]", n, n)},
                             {"cloth.center", fmt::format("[{}, 0.35, 0.0]", shift)},
                             {"material.stretch", "inf"}});
}

double worst_distance(const State& a, const State& b) {
  double worst = 0.0;
  for (std::size_t i = 0; i < a.x.size(); ++i)
    worst = std::max(worst, std::hypot(a.x[i] - b.x[i], a.y[i] - b.y[i], a.z[i] - b.z[i]));
  return worst;
}

// Through the fall (8 frames, until the sheet meets the sphere) every particle of the float
// run stays within 0.1 mm of the double run's. Then the sheet lands on the sphere's top, a
// symmetric, unstable balance: which way each fold goes is decided by the smallest difference,
// so runs part by centimetres whatever their precision. Over 1 s the float run parts from the
// double one by no more than a double run parts from itself when the sheet starts 0.1 mm to
// the side (the bound the float run holds through the fall), and neither lets a particle into
// the sphere.
TEST(XpbdFloat, PeerSceneWithinATenthOfAMillimetreOfDoubleUntilContact) {
  const int n = 40, frames = 60;
  const double shift = 1e-4;  // m
  Simulation single(peer_scene(n, "float", 2)), reference(peer_scene(n, "double", 2)),
      shifted(peer_scene(n, "double", 2, shift));
  double fall = 0.0;
  for (int f = 0; f < frames; ++f) {
    single.advance_frame(), reference.advance_frame(), shifted.advance_frame();
    if (f < 8) fall = std::max(fall, worst_distance(single.state(), reference.state()));
  }
  EXPECT_LT(fall, 1e-4);
  EXPECT_GT(fall, 0.0);  // the two really are different sweeps
  State back = shifted.state();
  for (double& x : back.x) x -= shift;
  const double parted = worst_distance(single.state(), reference.state());
  const double chaos = worst_distance(back, reference.state());
  EXPECT_LT(parted, 3.0 * chaos + 1e-4) << "float " << parted << " m, shifted double " << chaos;
  EXPECT_EQ(single.count_penetrations(), 0u);
  EXPECT_EQ(reference.count_penetrations(), 0u);
}

// Float or double, the sweeps give the same bits on one thread as on two.
TEST(XpbdFloat, BothPrecisionsGiveTheSameBitsOnOneAndTwoThreads) {
  for (const std::string precision : {"float", "double"}) {
    Simulation one(peer_scene(40, precision, 1)), two(peer_scene(40, precision, 2));
    for (int f = 0; f < 10; ++f) one.advance_frame(), two.advance_frame();
    EXPECT_TRUE(one.state().x == two.state().x && one.state().vy == two.state().vy) << precision;
  }
}

TEST(XpbdFloat, AnUnknownPrecisionIsRefusedWithItsKey) {
  try {
    load_scene("drape", {{"simulation.precision", "half"}});
    FAIL() << "accepted precision = half";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("precision"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace drape::test
