// Progressive tearing and cutting: the crack grows over many frames, from the notch tip, and
// splits the mesh into a valid manifold; mass is conserved; the log is deterministic; every
// solver survives the splits.
#include "helpers.h"

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>

namespace drape::test {
namespace {

double mass_of(const Model& m) {
  return std::accumulate(m.mass.begin(), m.mass.end(), 0.0);
}

bool finite(const State& s) {
  for (std::size_t i = 0; i < s.x.size(); ++i)
    if (!std::isfinite(s.x[i] + s.y[i] + s.z[i] + s.vx[i] + s.vy[i] + s.vz[i])) return false;
  return true;
}

// The triangle mesh is a manifold with boundary: no edge in more than two triangles, and the
// triangles around each vertex form one fan (connected through the edges at that vertex).
std::string manifold_defect(const Model& m) {
  std::map<std::pair<std::int32_t, std::int32_t>, int> edges;
  std::vector<std::vector<std::size_t>> fan(m.particle_count);
  for (std::size_t t = 0; t < m.triangles.size() / 3; ++t)
    for (int e = 0; e < 3; ++e) {
      const std::int32_t a = m.triangles[3 * t + e], b = m.triangles[3 * t + (e + 1) % 3];
      ++edges[{std::min(a, b), std::max(a, b)}];
      fan[std::size_t(a)].push_back(t);
    }
  for (const auto& [edge, count] : edges)
    if (count > 2)
      return fmt::format("edge {}-{} is in {} triangles", edge.first, edge.second, count);
  for (std::size_t v = 0; v < m.particle_count; ++v) {
    const auto& tris = fan[v];
    if (tris.empty()) return fmt::format("particle {} is in no triangle", v);
    std::vector<std::size_t> reached = {tris[0]};
    for (std::size_t i = 0; i < reached.size(); ++i)
      for (std::size_t t : tris) {
        if (std::find(reached.begin(), reached.end(), t) != reached.end()) continue;
        int shared = 0;  // vertices shared with reached[i]: 2 = an edge (v and one more)
        for (int j = 0; j < 3; ++j)
          for (int k = 0; k < 3; ++k)
            shared += m.triangles[3 * t + j] == m.triangles[3 * reached[i] + k];
        if (shared >= 2) reached.push_back(t);
      }
    if (reached.size() != tris.size())
      return fmt::format("the triangles around particle {} form {} fans", v, "several");
  }
  return "";
}

// The tear scene (progressive) at 35 x 35: the crack takes at least 0.2 s from its first break
// to its last, no frame breaks more than 10% of what ends up torn, the mass stays the sheet's
// through every split and the mesh stays a manifold.
TEST(Tearing, CrackGrowsOverManyFrames) {
  Simulation sim(load_scene("tear", {{"cloth.grid", "[35, 35]"}, {"simulation.substeps", "40"}}));
  const double mass = sim.model().total_mass;
  std::map<int, int> per_frame;
  for (int f = 1; f <= sim.settings().simulation.frame_count(); ++f) {
    sim.advance_frame();
    EXPECT_NEAR(mass_of(sim.model()), mass, 1e-12 * mass) << "frame " << f;
  }
  const auto& tears = sim.tears();
  ASSERT_GT(tears.size(), 30u);
  for (const TearEvent& t : tears) ++per_frame[t.frame];
  int most = 0;
  for (const auto& [frame, n] : per_frame) most = std::max(most, n);
  EXPECT_GE(tears.back().time - tears.front().time, 0.2);
  EXPECT_LE(most, 0.1 * double(tears.size())) << most << " of " << tears.size() << " in one frame";
  EXPECT_GE(sim.stats().pieces, 2u);  // it tore through
  EXPECT_TRUE(finite(sim.state()));
  EXPECT_EQ(manifold_defect(sim.model()), "");
  // The particles grew by the copies; the faces did not change.
  EXPECT_GT(sim.model().particle_count, 35u * 35u);
  EXPECT_EQ(sim.model().triangles.size(), 2u * 34u * 34u * 3u);
}

TEST(Tearing, RipEndsInExactlyTwoPieces) {
  if (kSanitized) GTEST_SKIP() << "a 5 s run: the release build checks it";
  Simulation sim(load_scene("rip"));
  for (int f = 1; f <= sim.settings().simulation.frame_count(); ++f) sim.advance_frame();
  EXPECT_EQ(sim.stats().pieces, 2u);
  EXPECT_EQ(manifold_defect(sim.model()), "");
  // The crack ran from the nick to the bottom edge: its last break is near the bottom.
  double lowest = 1e9;
  for (const TearEvent& t : sim.tears()) lowest = std::min(lowest, sim.model().rest_y[t.a]);
  EXPECT_LT(lowest, 0.7 + 0.03);
}

// A notch cut into the left side: the first edge to tear (not counting the cut) lies within two
// grid cells of the notch tip, in the rest configuration.
TEST(Tearing, NotchTearStartsAtTheTip) {
  // The sanitizer build runs it on a coarser grid (the release build at the scene's 70 x 70).
  std::vector<Override> o;
  if (kSanitized) o = {{"cloth.grid", "[35, 35]"}, {"simulation.substeps", "40"}};
  Simulation sim(load_scene("notch", o));
  const Settings& s = sim.settings();
  const Vec3 tip = s.cuts.front().to;
  const double cell = s.cloth.width / (s.cloth.nu - 1);
  const TearEvent* first = nullptr;
  for (int f = 1; f <= s.simulation.frame_count() && !first; ++f) {
    sim.advance_frame();
    for (const TearEvent& t : sim.tears())
      if (t.load > 0.0) {
        first = &t;
        break;
      }
  }
  ASSERT_NE(first, nullptr) << "nothing tore";
  const Model& m = sim.model();
  const Vec3 mid =
      0.5 * Vec3(m.rest_x[first->a] + m.rest_x[first->b], m.rest_y[first->a] + m.rest_y[first->b],
                 m.rest_z[first->a] + m.rest_z[first->b]);
  EXPECT_LT((mid - tip).norm(), 2.0 * cell) << "first tear at " << mid.transpose();
  EXPECT_GT(first->time, 0.1);  // it took load, not the cut itself
}

// The tearing load per unit width: the tension across the sheet's mid-height when the first
// edge tears and at its peak, on the tear scene at three resolutions. The strength is in N/m, so
// neither may depend on the grid.
struct Loads {
  double onset = 0.0, peak = 0.0;  // N/m
};

Loads tearing_load(int n) {
  Simulation sim(load_scene(
      "tear", {{"cloth.grid", fmt::format("[{0}, {0}]", n)},
               {"simulation.substeps", std::to_string(substeps_for_grid(load_scene("tear"), n))}}));
  const Model& m = sim.model();
  const Settings& s = sim.settings();
  const double across = s.cloth.center.y() + 0.3 * s.cloth.height / (n - 1);  // between two rows
  Loads out;
  for (int f = 1; f <= s.simulation.frame_count(); ++f) {
    sim.advance_frame();
    const State& st = sim.state();
    double force = 0.0;
    for (std::size_t k = 0; k < m.springs.size(); ++k) {
      const std::int32_t a = m.springs.a[k], b = m.springs.b[k];
      if (st.broken[k] || (m.rest_y[a] - across) * (m.rest_y[b] - across) >= 0.0) continue;
      const double dx = st.x[a] - st.x[b], dy = st.y[a] - st.y[b], dz = st.z[a] - st.z[b];
      const double length = std::sqrt(dx * dx + dy * dy + dz * dz);
      force += st.stiffness[k] * (length - m.springs.rest[k]) * std::abs(dy) / length;
    }
    out.peak = std::max(out.peak, force / s.cloth.width);
    if (out.onset == 0.0 && !sim.tears().empty()) out.onset = force / s.cloth.width;
    if (sim.stats().pieces > 1) break;  // torn through
  }
  return out;
}

TEST(Tearing, LoadPerWidthDoesNotDependOnTheGrid) {
  const double strength = load_scene("tear").tearing.strength_warp;
  if (kSanitized) GTEST_SKIP() << "three long runs: the release build checks them";
  const std::vector<int> sizes = {35, 70, 140};
  std::vector<Loads> loads;
  for (int n : sizes) loads.push_back(tearing_load(n));
  for (std::size_t i = 0; i < loads.size(); ++i) {
    EXPECT_NEAR(loads[i].onset / strength, 1.0, 0.1) << sizes[i];
    EXPECT_NEAR(loads[i].onset / loads[0].onset, 1.0, 0.15) << sizes[i] << " against " << sizes[0];
    // The peak comes while the crack runs and the pull goes on.
    EXPECT_GE(loads[i].peak, loads[i].onset) << sizes[i];
    EXPECT_NEAR(loads[i].peak / loads[0].peak, 1.0, 0.15) << sizes[i] << " against " << sizes[0];
    EXPECT_LT(loads[i].peak / strength, 1.4) << sizes[i];
  }
}

TEST(Tearing, TearLogIsBitIdenticalAcrossRuns) {
  auto run = [] {
    // The sanitizer build runs a coarser, shorter rip (the nick is then 5 edges).
    const std::vector<Override> o = kSanitized
                                        ? std::vector<Override>{{"cloth.grid", "[21, 21]"},
                                                                {"simulation.substeps", "40"},
                                                                {"simulation.duration", "1.5"}}
                                        : std::vector<Override>{{"simulation.duration", "2.0"}};
    Simulation sim(load_scene("rip", o));
    for (int f = 1; f <= sim.settings().simulation.frame_count(); ++f) sim.advance_frame();
    return sim.tears();
  };
  const std::vector<TearEvent> a = run(), b = run();
  ASSERT_EQ(a.size(), b.size());
  ASSERT_GT(a.size(), kSanitized ? 6u : 20u);  // the nick, and tears
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].time, b[i].time);
    EXPECT_EQ(a[i].a, b[i].a);
    EXPECT_EQ(a[i].b, b[i].b);
    EXPECT_EQ(a[i].load, b[i].load);
    EXPECT_EQ(a[i].position, b[i].position);
    EXPECT_EQ(a[i].piece_a, b[i].piece_a);
  }
}

// A scripted cut straight across a small sheet: two pieces, the particles along the cut
// duplicated, the mass and the faces unchanged, a manifold; then every solver steps the split
// sheet without a NaN and keeps it in two pieces. With the report's skip-one bending springs
// too: those that cross the cut break with it (they held the halves together).
TEST(Tearing, CutAcrossSplitsTheSheetForEverySolver) {
  for (const char* bending : {"dihedral", "springs"})
    for (const std::string& solver : solver_names()) {
      SCOPED_TRACE(fmt::format("{}, bending = {}", solver, bending));
      std::vector<Override> o = {{"simulation.solver", fmt::format("\"{}\"", solver)},
                                 {"simulation.duration", "0.5"},
                                 {"material.bending", fmt::format("\"{}\"", bending)}};
      if (solver == "implicit-euler") o.push_back({"simulation.substeps", "4"});
      if (solver == "explicit-euler") {  // it gains energy in every undamped mode
        o.push_back({"simulation.substeps", "400"});
        o.push_back({"material.damping", "0.05"});
      }
      Simulation sim(load_scene_text(
          "[simulation]\nsubsteps = 100\n[cloth]\ngrid = [11, 11]\nsize = [0.5, 0.5]\n"
          "center = [0, 1, 0]\nv_axis = [0, -1, 0]\n[[pin]]\nselect = \"edge:top\"\n"
          "[[cut]]\nfrom = [-0.3, 1.0, 0]\nto = [0.3, 1.0, 0]\ntime = 0.1\n",
          "cut.toml", "cut", "", o));
      const double mass = sim.model().total_mass;
      for (int f = 1; f <= sim.settings().simulation.frame_count(); ++f) sim.advance_frame();
      const Model& m = sim.model();
      EXPECT_EQ(sim.tears().size(), 10u) << solver;  // the 10 edges of the middle row
      EXPECT_EQ(m.particle_count, 11u * 11u + 11u) << solver;
      EXPECT_EQ(m.triangles.size(), 2u * 10u * 10u * 3u) << solver;
      EXPECT_NEAR(mass_of(m), mass, 1e-12 * mass) << solver;
      EXPECT_EQ(sim.stats().pieces, 2u) << solver;
      EXPECT_EQ(manifold_defect(m), "") << solver;
      EXPECT_TRUE(finite(sim.state())) << solver;
      // The lower half fell away from the upper one.
      double lowest = 1e9;
      for (double y : sim.state().y) lowest = std::min(lowest, y);
      EXPECT_LT(lowest, 0.75 - 0.2) << solver;
    }
}

// The library call the viewer uses: a cut along the sheet where it is now.
TEST(Tearing, LibraryCutFollowsTheSegment) {
  Simulation sim(load_scene_text("[cloth]\ngrid = [21, 21]\nsize = [1, 1]\ncenter = [0, 0, 0]\n",
                                 "cut.toml", "cut", ""));
  const std::size_t cut = sim.cut(Vec3(-0.5, 0, 0.2), Vec3(0.1, 0, 0.2));  // from the border in
  EXPECT_GE(cut, 12u);
  EXPECT_LE(cut, 14u);
  for (const TearEvent& t : sim.tears()) {
    EXPECT_NEAR(t.position.z(), 0.2, 0.026);  // along the line, within half a cell
    EXPECT_LE(t.position.x(), 0.1 + 0.026);
  }
  EXPECT_EQ(sim.stats().pieces, 1u);  // a slit, not a separation
  EXPECT_EQ(manifold_defect(sim.model()), "");
}

}  // namespace
}  // namespace drape::test
