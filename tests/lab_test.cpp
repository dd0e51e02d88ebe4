// The textile lab: the cantilever against the elastica, the material library.
#include "helpers.h"

#include <gtest/gtest.h>

#include <fmt/format.h>
#include <cmath>

namespace drape::test {
namespace {

// The overhang of the default material (B = 1e-5 N*m, 0.2 kg/m^2) that gives Gamma.
double overhang_for(double gamma) {
  const MaterialSettings m = material_library().front();
  return std::cbrt(gamma * m.bend_warp / (m.density * 9.81));
}

CantileverShape shape_at(double gamma, int segments, bool bias = false) {
  CantileverSetup setup;
  setup.segments = segments;
  setup.bias = bias;
  const double length = overhang_for(gamma);
  return cantilever_shape(load_scene_text(cantilever_scene(setup, length), "strip", "strip", ""),
                          length);
}

// Small deflection: the inextensible elastica at Gamma = 0.5 drops the tip by 0.06231 L (a
// shooting solution of B theta'' = -W g (L - s) cos theta; 1/8 Gamma = 0.0625 linearised).
TEST(Cantilever, SmallDeflectionMatchesTheElastica) {
  const CantileverShape s = shape_at(0.5, 40);
  EXPECT_NEAR(s.tip_drop / s.overhang, 0.06231, 0.02 * 0.06231);
}

// At Gamma = 8 the elastica's chord angle is 41.49 degrees: ASTM D1388's 41.5 degree line.
TEST(Cantilever, ChordAngleAtGammaEightIsTheStandardsAndConverges) {
  const double exact = 41.487;
  double previous = 1e9;
  for (int segments : {10, 20, 40}) {
    const double error = std::abs(shape_at(8.0, segments).chord_angle - exact);
    EXPECT_LT(error, previous) << segments << " segments";
    previous = error;
    if (segments == 40) {
      EXPECT_LT(error, 1.0);
    }
  }
}

// A strip cut at 45 degrees to the grid (its sides straight along the cell diagonals) sits at the
// angle of a strip along the rows: the grid has no preferred direction under load either. With
// the sides cut as staircases of whole cells this was 43.5-46.3 degrees against 41; now the
// difference is 1.3 / 0.7 / 0.4 degrees at 10 / 20 / 40 segments (the rows and columns that end
// on a 45 degree side leave half a triangle each unbent, a rigidity deficit of h / 2W).
TEST(Cantilever, BiasStripSitsAtTheAngleOfAStraightOne) {
  for (int segments : kSanitized ? std::vector<int>{10} : std::vector<int>{10, 20, 40}) {
    const CantileverShape straight = shape_at(8.0, segments), bias = shape_at(8.0, segments, true);
    EXPECT_NEAR(bias.chord_angle, straight.chord_angle, 1.5) << segments << " segments";
  }
}

// A clamp bends at its region's edge, not at the last particle it holds (model.cpp,
// angle_clamp): the platform's box ending a quarter or half a segment past the particle at
// x = 0 holds the same particles, but leaves L - e free, and the small-deflection tip drop
// scales as the free length^4 (the drop with the old bake, at the held particle, was the same
// for every e).
TEST(Cantilever, AClampBendsWhereItsRegionEndsBetweenParticles) {
  CantileverSetup setup;
  setup.segments = 20;
  const double length = overhang_for(0.5), h = length / setup.segments;
  auto drop_with_edge = [&](double edge) {
    std::string text = cantilever_scene(setup, length);
    const std::string key = "box:-1e9,-1e9,-1e9,";
    const std::size_t at = text.find(key) + key.size();
    text.replace(at, text.find(',', at) - at, fmt::format("{}", edge));
    return cantilever_shape(load_scene_text(text, "strip", "strip", ""), length).tip_drop;
  };
  const double at_node = drop_with_edge(1e-9);
  for (double e : {0.25, 0.5, 0.75}) {
    const double expected = std::pow(1.0 - e * h / length, 4);
    EXPECT_NEAR(drop_with_edge(e * h) / at_node, expected, 0.01) << e << " of a segment";
  }
}

// The lab inverts the test: its bending length matches (B / (W g))^(1/3) for every material.
TEST(Cantilever, LabBendingLengthMatchesEveryLibraryMaterial) {
  // The sanitizer build checks three materials, warp only (the release build all, both ways).
  const std::vector<MaterialSettings> library = material_library();
  const std::size_t count = kSanitized ? 3 : library.size();
  for (std::size_t i = 0; i < count; ++i) {
    const MaterialSettings& m = library[i];
    for (bool weft : {false, true}) {
      if (kSanitized && weft) continue;
      CantileverSetup setup;
      setup.material = m.name;
      setup.weft = weft;
      setup.segments = 20;
      const CantileverResult r = cantilever_test(setup);
      const double b = weft ? m.bend_weft : m.bend_warp;
      const double expected = std::cbrt(b / (m.density * 9.81));
      EXPECT_NEAR(r.bending_length / expected, 1.0, 0.03) << m.name << (weft ? " weft" : " warp");
      EXPECT_NEAR(r.tries.back().chord_angle, kCantileverAngle, 0.02) << m.name;
    }
  }
}

DrapeResult drape_of(const std::vector<Override>& overrides, double edge) {
  DrapeSetup setup;
  setup.material = "cotton-shirting";
  setup.edge = edge;
  setup.overrides = overrides;
  return drape_test(setup);
}

// Edge length of the specimen grid: the lab's default; the sanitized build runs a coarser one.
constexpr double kEdge = kSanitized ? 0.015 : 0.0075;

// The Cusick coefficient of a nearly inextensible fabric depends on the bending length
// (B / W g)^(1/3) alone: doubling the weight and the rigidity (and the membrane moduli and
// damping, which keeps the fabric as inextensible and as damped under the doubled load) leaves
// it where it was. With the membrane left alone the folds can settle into another pattern
// (0.638 against 0.726 at 1 cm).
TEST(Drape, DoublingWeightAndRigidityKeepsTheCoefficient) {
  const DrapeResult base = drape_of({}, kEdge);
  const DrapeResult doubled = drape_of({{"material.density", "0.24"},
                                        {"material.bend_warp", "1.96e-5"},
                                        {"material.bend_weft", "1.38e-5"},
                                        {"material.stretch_warp", "8140"},
                                        {"material.stretch_weft", "8066"},
                                        {"material.shear", "112"},
                                        {"material.damping", "0.016"}},
                                       kEdge);
  EXPECT_GT(base.coefficient, 0.3);
  EXPECT_LT(base.coefficient, 0.95);
  EXPECT_NEAR(doubled.coefficient, base.coefficient, 0.02);
  EXPECT_NEAR(base.specimen_area, M_PI * 0.15 * 0.15, 0.01 * M_PI * 0.15 * 0.15);
  EXPECT_GE(base.nodes, 4);
}

// A stiffer fabric stands out further from the disk.
TEST(Drape, CoefficientGrowsWithRigidity) {
  double previous = 0.0;
  for (const char* bend : {"2e-6", "1e-5", "5e-5"}) {
    const DrapeResult r = drape_of({{"material.bend", bend}}, kEdge);
    EXPECT_GT(r.coefficient, previous + 0.02) << bend;
    previous = r.coefficient;
  }
}

// Halving the grid spacing from the lab's default 7.5 mm to 3.75 mm, on a seeded specimen loaded
// slowly (the default ramp), moves the coefficient by 0.037 (0.616 -> 0.653, 7 and 6 nodes; from
// 1 cm to 7.5 mm it moves by 0.021): first order in h, and the 0.02 is not reached (see
// docs/validation.md, "Convergence"). Dropped, the move was 0.041 (0.673 -> 0.714, 10 and 11
// nodes); before the clamp baked its bending at the disk's rim rather than at the staircase of
// held particles inside it, 0.095. The sanitizer build skips it: the 3.75 mm specimen takes
// minutes there.
TEST(Drape, HalvingTheEdgeChangesTheCoefficientLittle) {
  if (kSanitized) GTEST_SKIP() << "a 3.75 mm specimen; the release build runs it";
  auto seeded = [](double edge) {
    DrapeSetup setup;
    setup.material = "cotton-shirting";
    setup.edge = edge;
    setup.seed = 1;
    return drape_test(setup);
  };
  const DrapeResult coarse = seeded(0.0075), fine = seeded(0.00375);
  EXPECT_NEAR(fine.coefficient, coarse.coefficient, 0.05);
}

TEST(Drape, CliWritesTheShadowAndRefusesToOverwrite) {
  const std::string dir = scratch_dir("lab_drape");
  const std::string keep = dir + "/notes.txt";
  std::FILE* f = std::fopen(keep.c_str(), "w");
  std::fputs("mine\n", f);
  std::fclose(f);
  const CliResult refused = run_cli("lab drape silk --edge 0.02 --out " + dir);
  EXPECT_EQ(refused.code, 3) << refused.output;
  const CliResult r = run_cli("lab drape silk --edge 0.02 --force --out " + dir);
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("drape coefficient DC"), std::string::npos) << r.output;
  EXPECT_TRUE(std::filesystem::exists(dir + "/shadow.png"));
  EXPECT_TRUE(std::filesystem::exists(dir + "/frame_rest.obj"));
  EXPECT_TRUE(std::filesystem::exists(keep));
  EXPECT_EQ(run_cli("lab drape silk --set material.density=-1 --out " + dir + "/x").code, 2);
}

// The message of the lab's refusal of a setup, or "" if it is taken.
template <typename F>
std::string refusal(F&& f) {
  try {
    f();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kInput) << e.what();
    return e.what();
  }
  return "";
}

// A setup out of range is refused where it enters, naming the parameter, its value and the
// range, not by the generated scene's keys (cloth.grid, material.drag = inf) or with DC = 1.
TEST(Drape, SetupsOutOfRangeAreRefusedByName) {
  auto drape_refusal = [](auto change) {
    DrapeSetup setup;
    change(setup);
    return refusal([&] { (void)drape_test(setup); });
  };
  const double nan = std::nan("");
  const std::string smaller = drape_refusal([](DrapeSetup& s) { s.specimen = 0.1; });
  EXPECT_NE(smaller.find("lab drape: specimen must be larger than the disk"), std::string::npos)
      << smaller;
  EXPECT_NE(smaller.find("specimen 0.1 m, disk 0.18 m"), std::string::npos) << smaller;
  EXPECT_NE(drape_refusal([](DrapeSetup& s) { s.specimen = 0.18; }).find("larger than the disk"),
            std::string::npos);
  const std::string disk = drape_refusal([](DrapeSetup& s) { s.disk = -1.0; });
  EXPECT_NE(disk.find("disk must be a diameter in metres greater than 0, not -1"),
            std::string::npos)
      << disk;
  for (const double edge : {0.0, nan, 0.5}) {
    const std::string e = drape_refusal([edge](DrapeSetup& s) { s.edge = edge; });
    EXPECT_NE(e.find(fmt::format("edge must be from 7.5e-05 m (specimen / 4000) to 0.06 m"
                                 " (the overhang, (specimen - disk) / 2), not {}",
                                 edge)),
              std::string::npos)
        << e;
  }
  const std::string ramp = drape_refusal([nan](DrapeSetup& s) { s.ramp = nan; });
  EXPECT_NE(ramp.find("ramp must be from 0 to 1000 periods, not nan"), std::string::npos) << ramp;
  EXPECT_NE(drape_refusal([](DrapeSetup& s) { s.specimen = INFINITY; }).find("specimen must be"),
            std::string::npos);

  auto cantilever_refusal = [](auto change) {
    CantileverSetup setup;
    change(setup);
    return refusal([&] { (void)cantilever_test(setup); });
  };
  const std::string segments = cantilever_refusal([](CantileverSetup& s) { s.segments = 0; });
  EXPECT_NE(segments.find("lab cantilever: segments must be from 4 to 2000, not 0"),
            std::string::npos)
      << segments;
  const std::string width = cantilever_refusal([nan](CantileverSetup& s) { s.width = nan; });
  EXPECT_NE(width.find("width must be a strip width in metres above 0 and at most 1, not nan"),
            std::string::npos)
      << width;
  EXPECT_NE(refusal([] { (void)cantilever_scene(CantileverSetup{}, 0.0); }).find("overhang"),
            std::string::npos);
}

// `drape lab drape --ramp nan` ran as --ramp 0: CLI11's range lets NaN through.
TEST(Drape, CliRefusesANonFiniteRampOrEdge) {
  const std::string dir = scratch_dir("lab_drape_nan");
  const CliResult ramp = run_cli("lab drape default --ramp nan --out " + dir);
  EXPECT_EQ(ramp.code, 2) << ramp.output;
  EXPECT_NE(ramp.output.find("--ramp: must be a number from 0 to 1000, not nan"), std::string::npos)
      << ramp.output;
  const CliResult edge = run_cli("lab validate --edge inf --out " + dir);
  EXPECT_EQ(edge.code, 2) << edge.output;
  EXPECT_NE(edge.output.find("must be a number from 0.001 to 0.05, not inf"), std::string::npos)
      << edge.output;
  EXPECT_TRUE(std::filesystem::is_empty(dir));
}

TEST(Materials, LibraryHasTheFabricsWithSourcesAndSaneValues) {
  const std::vector<MaterialSettings> lib = material_library();
  for (const char* name : {"silk", "cotton-shirting", "cotton-jersey", "denim", "wool", "linen",
                           "polyester", "leather", "rubber-sheet"}) {
    const auto it = std::find_if(lib.begin(), lib.end(),
                                 [name](const MaterialSettings& m) { return m.name == name; });
    ASSERT_NE(it, lib.end()) << name;
    EXPECT_FALSE(it->source.empty()) << name;
    EXPECT_GT(it->bend_warp, 1e-8) << name;
    EXPECT_LT(it->bend_warp, 1e-2) << name;
    EXPECT_GT(it->tear_warp, 0.05 * it->stretch_warp) << name;
  }
  // A scene names one and overrides single fields.
  const Settings s = load_scene_text(
      "[cloth]\nmaterial = \"denim\"\n[material]\nbend_weft = 3e-5\n", "m.toml", "m", "");
  EXPECT_EQ(s.material.name, "denim");
  EXPECT_DOUBLE_EQ(s.material.bend_weft, 3e-5);
  EXPECT_DOUBLE_EQ(s.material.bend_warp, 1.6e-5);
}

TEST(Materials, BadNamesAndSpringSizedRigiditiesAreExplained) {
  auto error_of = [](const std::string& text) {
    try {
      (void)load_scene_text(text, "bad.toml", "bad", "");
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  const std::string name = error_of("[cloth]\nmaterial = \"demin\"\n");
  EXPECT_NE(name.find("denim"), std::string::npos) << name;
  const std::string bend = error_of("[material]\nbend = 5.0\n");
  EXPECT_NE(bend.find("bad.toml:2"), std::string::npos) << bend;
  EXPECT_NE(bend.find("bend_spring"), std::string::npos) << bend;
  EXPECT_FALSE(error_of("[material]\nbending = \"hinge\"\n").empty());
}

TEST(Materials, CliListsTheLibraryAndRunsTheCantilever) {
  const CliResult list = run_cli("materials");
  EXPECT_EQ(list.code, 0);
  EXPECT_NE(list.output.find("rubber-sheet"), std::string::npos) << list.output;
  const CliResult lab = run_cli("lab cantilever silk --segments 10 --direction weft");
  EXPECT_EQ(lab.code, 0) << lab.output;
  EXPECT_NE(lab.output.find("bending length c"), std::string::npos) << lab.output;
  EXPECT_EQ(run_cli("lab cantilever no-such-fabric").code, 2);
}

}  // namespace
}  // namespace drape::test
