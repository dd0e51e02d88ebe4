// Self-collision: the fold and twist scenes end with no intersecting triangle pairs (counted
// by the exact triangle-triangle test, not by the contact list), while without self-collision
// the same scenes pass through themselves; the counter itself is checked on known cases.
#include "helpers.h"

#include "collision/collider.h"
#include "collision/self.h"

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <cmath>
#include <cstring>

namespace drape::test {
namespace {

// Runs a scene and returns the largest self_intersections over its frames.
std::size_t worst_intersections(const std::string& scene, std::vector<Override> o) {
  Simulation sim(load_scene(scene, o));
  std::size_t worst = 0;
  for (int f = 0; f < sim.settings().simulation.frame_count(); ++f) {
    sim.advance_frame();
    worst = std::max(worst, sim.stats().self_intersections);
  }
  return worst;
}

std::vector<Override> smaller(const std::string& scene) {
  if (!kSanitized) return {};
  if (scene == "fold") return {{"simulation.duration", "1.5"}, {"cloth.grid", "[21, 21]"}};
  return {{"simulation.duration", "2.0"}, {"cloth.grid", "[31, 9]"}};
}

TEST(SelfCollision, FoldEndsWithoutIntersections) {
  EXPECT_EQ(worst_intersections("fold", smaller("fold")), 0u);
}

TEST(SelfCollision, TwistEndsWithoutIntersections) {
  EXPECT_EQ(worst_intersections("twist", smaller("twist")), 0u);
}

TEST(SelfCollision, WithoutItTheSameScenesPassThroughThemselves) {  // the checks above can fail
  auto off = [](std::vector<Override> o) {
    o.push_back({"collision.self", "false"});
    return o;
  };
  EXPECT_GT(worst_intersections("fold", off(smaller("fold"))), 10u);
  EXPECT_GT(worst_intersections("twist", off(smaller("twist"))), 10u);
}

TEST(SelfCollision, EverySolverKeepsTheFoldApart) {
  for (const std::string& solver : solver_names()) {
    std::vector<Override> o = {
        {"simulation.solver", solver}, {"cloth.grid", "[21, 21]"}, {"simulation.duration", "1.5"}};
    if (solver == "explicit-euler") o.push_back({"simulation.substeps", "600"});
    if (solver == "implicit-euler") o.push_back({"simulation.substeps", "20"});
    if (solver == "xpbd") o.push_back({"simulation.substeps", "20"});
    // The sanitizer build checks the two solvers with their own contact constraints.
    if (kSanitized && solver != "implicit-euler" && solver != "xpbd") continue;
    EXPECT_EQ(worst_intersections("fold", o), 0u) << solver;
  }
}

TEST(SelfCollision, SameBitsOnOneAndTwoThreads) {
  std::vector<double> result[2];
  for (int threads : {1, 2}) {
    Simulation sim(load_scene("fold", {{"simulation.threads", std::to_string(threads)},
                                       {"cloth.grid", kSanitized ? "[21, 21]" : "[41, 41]"},
                                       {"simulation.duration", "1.2"}}));
    for (int f = 0; f < 72; ++f) sim.advance_frame();
    for (const auto* v : {&sim.state().x, &sim.state().y, &sim.state().z, &sim.state().vx})
      result[threads - 1].insert(result[threads - 1].end(), v->begin(), v->end());
  }
  ASSERT_EQ(result[0].size(), result[1].size());
  EXPECT_EQ(0, std::memcmp(result[0].data(), result[1].data(), result[0].size() * sizeof(double)));
}

// Two triangles: one flat, one standing through it (1 intersection), lifted clear (0), and
// sharing a vertex (neighbours are never counted).
TEST(SelfIntersections, CountsACrossingPairAndNothingElse) {
  Model m = particles_model({Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 0, 1), Vec3(0.2, -0.5, 0.2),
                             Vec3(0.3, 0.5, 0.2), Vec3(0.2, 0.5, 0.3)},
                            0.1);
  m.triangles = {0, 1, 2, 3, 4, 5};
  State s = State::from_model(m);
  EXPECT_EQ(detail::count_self_intersections(m, s), 1u);
  for (int i = 3; i < 6; ++i) s.y[i] += 0.6;
  EXPECT_EQ(detail::count_self_intersections(m, s), 0u);
  m.triangles = {0, 1, 2, 0, 4, 5};  // through the first, but sharing vertex 0
  s = State::from_model(m);
  EXPECT_EQ(detail::count_self_intersections(m, s), 0u);
}

TEST(SelfCollision, KeepsTheThicknessBetweenLayers) {
  // After the fold settles, no vertex of the upper layer is nearer the lower layer's
  // triangles than a fraction of the thickness.
  Simulation sim(load_scene("fold", {{"simulation.duration", "2.0"},
                                     {"cloth.grid", kSanitized ? "[21, 21]" : "[41, 41]"}}));
  for (int f = 0; f < (kSanitized ? 90 : 120); ++f) sim.advance_frame();
  const State& s = sim.state();
  const Model& m = sim.model();
  const double h = sim.settings().collision.self_thickness;
  double nearest = 1e9;
  const int nu = m.grid_nu;
  for (int j = 0; j < m.grid_nv / 3; ++j)  // rows of the lifted edge's third (upper layer)
    for (int i = 0; i < nu; ++i) {
      const std::size_t p = std::size_t(j * nu + i);
      for (std::size_t t = 0; t < m.triangles.size(); t += 3) {
        const std::int32_t* v = &m.triangles[t];
        if (v[0] / nu < 2 * m.grid_nv / 3) continue;  // lower layer: the far third of rows
        detail::TriangleFeature feature;
        const Vec3 q = detail::closest_on_triangle(
            Vec3(s.x[p], s.y[p], s.z[p]), Vec3(s.x[v[0]], s.y[v[0]], s.z[v[0]]),
            Vec3(s.x[v[1]], s.y[v[1]], s.z[v[1]]), Vec3(s.x[v[2]], s.y[v[2]], s.z[v[2]]), feature);
        nearest = std::min(nearest, (Vec3(s.x[p], s.y[p], s.z[p]) - q).norm());
      }
    }
  EXPECT_GT(nearest, 0.5 * h);
  EXPECT_LT(nearest, 0.1);  // and the layers do touch: the fold happened
}

// The tree walk skips a flat sheet's pairs, even those within the search reach at rest; it
// still searches where a triangle is squeezed thin in the sheet's own plane.
TEST(SelfCollision, SkipsAFlatSheetButNotASqueezedTriangle) {
  auto candidates = [](double size, bool squeeze) {
    Simulation sim(load_scene(
        "fold", {{"cloth.grid", "[20, 20]"}, {"cloth.size", fmt::format("[{0}, {0}]", size)}}));
    const Model& m = sim.model();
    State s = sim.state();
    if (squeeze) {  // a middle triangle's first corner moved towards its opposite edge, 3 mm off
      const std::int32_t* v = &m.triangles[3 * (m.triangles.size() / 6)];
      const Vec3 a(s.x[v[0]], s.y[v[0]], s.z[v[0]]), b(s.x[v[1]], s.y[v[1]], s.z[v[1]]),
          c(s.x[v[2]], s.y[v[2]], s.z[v[2]]);
      const double height = (b - a).cross(c - a).norm() / (c - b).norm();
      const Vec3 mid = 0.5 * (b + c), moved = mid + (a - mid) * (0.003 / height);
      s.x[v[0]] = moved.x(), s.y[v[0]] = moved.y(), s.z[v[0]] = moved.z();
    }
    detail::SelfCollision self(m, sim.settings().collision);
    const std::vector<double> x = s.x, y = s.y, z = s.z;
    self.resolve(m, s, x, y, z, 1);
    return self.candidate_pairs();
  };
  // 5 mm spacing: pairs 5 and 7 mm apart lie within the 8 mm reach of a 4 mm thickness.
  EXPECT_EQ(candidates(0.095, false), 0u);
  // 20 mm spacing: flat, nothing; squeezed, the corner against the triangle across the edge.
  EXPECT_EQ(candidates(0.38, false), 0u);
  EXPECT_GT(candidates(0.38, true), 0u);
}

TEST(SelfCollision, FollowsTheMeshWhenItTears) {
  // A scripted cut splits the sheet while self-collision runs: the edge list and candidates
  // follow the new mesh (particles are appended by the split).
  Simulation sim(load_scene("notch", {{"cloth.grid", "[25, 25]"},
                                      {"simulation.substeps", "30"},
                                      {"collision.self", "true"},
                                      {"simulation.duration", "1.5"}}));
  const std::size_t before = sim.model().particle_count;
  for (int f = 0; f < 90; ++f) sim.advance_frame();
  EXPECT_GT(sim.model().particle_count, before);
  EXPECT_EQ(sim.stats().self_intersections, 0u);
}

TEST(SelfCollision, SceneKeysAreValidated) {
  EXPECT_THROW(load_scene("fold", {{"collision.self_thickness", "-1"}}), Error);
  EXPECT_THROW(load_scene("fold", {{"collision.self_friction", "0.5"},
                                   {"collision.self_static_friction", "0.2"}}),
               Error);
  EXPECT_THROW(load_scene("fold", {{"collision.selff", "true"}}), Error);
}

}  // namespace
}  // namespace drape::test
