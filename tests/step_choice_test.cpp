// substeps = "auto": each solver's own step (src/solvers/step_choice.cpp).
#include <drape/drape.h>

#include "helpers.h"

#include <gtest/gtest.h>
#include <algorithm>

#include <fmt/format.h>

namespace drape::test {
namespace {

int chosen(const std::string& scene, const std::string& solver) {
  return Simulation(
             load_scene(scene, {{"simulation.solver", solver}, {"simulation.substeps", "auto"}}))
      .resolved()
      .substeps;
}

TEST(StepChoice, EachSolverPicksAStepForItsKind) {
  // drape: a 1.5 m sheet, 70^2 at 500 N/m; the scene gives 80 substeps, auto 64 (stable, and
  // the sheet settles on the sphere at the same 2 % strain).
  const int symplectic = chosen("drape", "symplectic-euler");
  EXPECT_GE(symplectic, 50);
  EXPECT_LE(symplectic, 160);
  EXPECT_EQ(chosen("drape", "verlet"), symplectic);
  EXPECT_GT(chosen("drape", "explicit-euler"), 10 * symplectic);  // it needs damping to win
  EXPECT_EQ(chosen("hanging", "implicit-euler"), 2);
  // Self-collision on (drape): steps that move 1 m/s (projective: 4 m/s) cloth at most its
  // 4 mm thickness.
  EXPECT_EQ(chosen("drape", "implicit-euler"), 5);
  EXPECT_EQ(chosen("drape", "projective"), 17);
  EXPECT_EQ(chosen("drape", "xpbd"), 69);  // one sweep per edge across the sheet
  // An integer is kept as written.
  EXPECT_EQ(Simulation(load_scene("drape", {{"simulation.substeps", "7"}})).resolved().substeps, 7);
}

// The large-step solvers' automatic step keeps self-collision whole: the sheet folding onto
// itself at 30^2 over a second crosses no triangle pair (at two steps a frame, implicit Euler
// left 97 crossing pairs and projective 328).
TEST(StepChoice, TheLargeStepSolversKeepAFoldFromCrossingItself) {
  if (kSanitized) GTEST_SKIP() << "a second of a 30^2 fold; the release suite runs it";
  for (const char* solver : {"implicit-euler", "projective"}) {
    SCOPED_TRACE(solver);
    Simulation sim(load_scene("fold", {{"simulation.solver", solver},
                                       {"simulation.substeps", "auto"},
                                       {"cloth.grid", "[30, 30]"}}));
    std::size_t worst = 0;
    for (int f = 0; f < 60; ++f) {
      sim.advance_frame();
      worst = std::max(worst, sim.stats().self_intersections);
    }
    EXPECT_EQ(worst, 0u);
  }
}

TEST(StepChoice, AutoIsTheDefaultAndIsRefusedMisspelt) {
  const Settings s = load_scene_text("[cloth]\ngrid = [5, 5]\n", "<test>", "test", "");
  EXPECT_TRUE(s.simulation.auto_substeps());
  const Simulation sim(s);
  EXPECT_GT(sim.resolved().substeps, 0);
  EXPECT_DOUBLE_EQ(sim.dt(), 1.0 / (sim.settings().simulation.fps * sim.resolved().substeps));
  EXPECT_TRUE(sim.settings().simulation.auto_substeps());  // as read: the choice is beside it
  try {
    (void)load_scene_text("[simulation]\nsubsteps = \"automatic\"\n", "<test>", "test", "");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("substeps"), std::string::npos) << e.what();
  }
}

// Every built-in scene with every solver at its own step runs a few frames without blowing up
// (the grids made small to keep it quick).
TEST(StepChoice, EveryBuiltInSceneRunsWithEverySolverOnAuto) {
  for (const BuiltinScene& b : builtin_scenes()) {
    const bool grid = load_scene(b.name).cloth.is_grid();
    for (const std::string& solver : solver_names()) {
      if (kSanitized && solver == "explicit-euler") continue;  // thousands of steps a frame
      std::vector<Override> o = {{"simulation.solver", solver}, {"simulation.substeps", "auto"}};
      if (grid) o.push_back({"cloth.grid", "[12, 12]"});
      Simulation sim(load_scene(b.name, o));
      try {
        for (int f = 0; f < 3; ++f) sim.advance_frame();
      } catch (const Error& e) {
        ADD_FAILURE() << b.name << " with " << solver << ": " << e.what();
      }
    }
  }
}

TEST(StepChoice, InfoPrintsTheStepChosen) {
  const CliResult r =
      run_cli("info incline --set simulation.solver=xpbd --set simulation.substeps=auto");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("60 fps x 10 substeps, chosen by the solver"), std::string::npos)
      << r.output;
}

}  // namespace
}  // namespace drape::test
