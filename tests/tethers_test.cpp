// XPBD's tethers (long-range attachments, Kim, Chentanez & Mueller 2012): an inextensible sheet
// held by two corners as far apart as the edge between them is long.
#include "helpers.h"

#include <gtest/gtest.h>
#include <cmath>

namespace drape::test {
namespace {

// A 1 m sheet hanging from its two top corners, inextensible, 20 substeps of one sweep: the
// hanging cloth pulls on the top edge, whose ends are exactly its rest length apart.
Settings hanging_inextensible(bool tethers, int threads = 0) {
  return load_scene("hanging",
                    {{"cloth.grid", "[30, 30]"},  // coarser grids stretch too little to tell
                     {"simulation.solver", "\"xpbd\""},
                     {"simulation.substeps", "20"},
                     {"simulation.tethers", tethers ? "true" : "false"},
                     {"simulation.threads", std::to_string(threads)},
                     {"material.stretch", "inf"}});
}

// Largest strain of the structural springs.
double max_strain(const Simulation& sim) {
  const Model& m = sim.model();
  const State& s = sim.state();
  double worst = 0.0;
  for (std::size_t e = 0; e < m.springs.size(); ++e) {
    if (m.springs.kind[e] != SpringKind::kStructural) continue;
    const auto a = std::size_t(m.springs.a[e]), b = std::size_t(m.springs.b[e]);
    const double len = std::hypot(s.x[a] - s.x[b], s.y[a] - s.y[b], s.z[a] - s.z[b]);
    worst = std::max(worst, len / m.springs.rest[e] - 1.0);
  }
  return worst;
}

TEST(Tethers, KeepEveryParticleWithinItsRestDistanceOfEachPin) {
  Simulation with(hanging_inextensible(true)), without(hanging_inextensible(false));
  for (int f = 0; f < 60; ++f) with.advance_frame(), without.advance_frame();
  const Model& m = with.model();
  const State& s = with.state();
  double excess = 0.0;  // m, beyond the rest distance to a pin
  for (std::int32_t p : with.kinematics().pinned)
    for (std::size_t i = 0; i < m.particle_count; ++i) {
      const auto q = std::size_t(p);
      const double rest = std::hypot(m.rest_x[i] - m.rest_x[q], m.rest_y[i] - m.rest_y[q],
                                     m.rest_z[i] - m.rest_z[q]);
      excess =
          std::max(excess, std::hypot(s.x[i] - s.x[q], s.y[i] - s.y[q], s.z[i] - s.z[q]) - rest);
    }
  // Each particle projects onto its tethers one after the other, so the last one holds exactly
  // and the first within what the second moved it: well under a millimetre on this 1 m sheet.
  EXPECT_LT(excess, 1e-3);
  // The sweeps alone leave the top edge stretched; the tethers hold it to a fraction of that.
  const double strain_with = max_strain(with), strain_without = max_strain(without);
  EXPECT_GT(strain_without, 0.05);
  EXPECT_LT(strain_with, 0.3 * strain_without) << strain_with << " vs " << strain_without;
}

TEST(Tethers, LetGoWhenThePinsDo) {
  Simulation sim(hanging_inextensible(true));
  for (int f = 0; f < 30; ++f) sim.advance_frame();
  const auto mean_y = [&] {
    double sum = 0.0;
    for (double y : sim.state().y) sum += y;
    return sum / double(sim.state().y.size());
  };
  const double before = mean_y();
  for (std::int32_t p : std::vector<std::int32_t>(sim.kinematics().pinned))
    sim.set_pinned(p, false);
  for (int f = 0; f < 30; ++f) sim.advance_frame();
  // Released, the sheet falls: half a second of free fall is 1.23 m, less what the air (drag
  // 0.3) and the swing take; held back by tethers it would not drop at all.
  EXPECT_GT(before - mean_y(), 0.8);
}

TEST(Tethers, OneAndTwoThreadsGiveIdenticalBits) {
  std::vector<double> result[2];
  for (int threads : {1, 2}) {
    Simulation sim(hanging_inextensible(true, threads));
    for (int f = 0; f < 20; ++f) sim.advance_frame();
    const State& s = sim.state();
    for (const auto* v : {&s.x, &s.y, &s.z, &s.vx, &s.vy, &s.vz})
      result[threads - 1].insert(result[threads - 1].end(), v->begin(), v->end());
  }
  EXPECT_TRUE(result[0] == result[1]);
}

TEST(Tethers, AreRefusedForOtherSolvers) {
  try {
    (void)load_scene("hanging", {{"simulation.tethers", "true"}});
    FAIL() << "tethers with symplectic-euler were accepted";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("simulation.tethers"), std::string::npos) << what;
    EXPECT_NE(what.find("xpbd"), std::string::npos) << what;
  }
}

}  // namespace
}  // namespace drape::test
