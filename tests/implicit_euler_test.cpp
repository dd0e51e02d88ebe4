// Implicit Euler's iteration cap, reported: stats.csv's solver_converged and a CLI warning; its
// landing at one step a frame. (Its friction at one step a frame is checked on the incline,
// contact_test.cpp.)
#include <drape/drape.h>

#include "helpers.h"

#include <gtest/gtest.h>

#include <fmt/format.h>
#include <algorithm>
#include <fstream>
#include <sstream>

namespace drape::test {
namespace {

std::vector<Override> capped(int cap) {
  return {{"cloth.grid", "[8, 8]"},
          {"simulation.solver", "implicit-euler"},
          {"simulation.substeps", "1"},
          {"simulation.cg_max_iterations", std::to_string(cap)}};
}

TEST(ImplicitEuler, AnIterationCapHitClearsSolverConverged) {
  Simulation loose(load_scene("hanging", capped(500)));
  Simulation tight(load_scene("hanging", capped(2)));
  bool loose_converged = true, tight_converged = true;
  for (int f = 0; f < 3; ++f) {
    loose.advance_frame();
    tight.advance_frame();
    loose_converged = loose_converged && loose.stats().solver_converged;
    tight_converged = tight_converged && tight.stats().solver_converged;
  }
  EXPECT_TRUE(loose_converged);
  EXPECT_FALSE(tight_converged);
}

// The Cholesky preconditioner (solvers/block_factor.h) solves the same system: the hanging
// sheet and the incline's contacts with friction end where block-Jacobi CG puts them, to well
// under the tolerance's scale, in a fraction of the iterations.
TEST(ImplicitEuler, TheCholeskyPreconditionerSolvesTheSameSystemInFewIterations) {
  for (const char* scene : {"hanging", "incline"}) {
    std::vector<Override> base = {{"simulation.solver", "implicit-euler"},
                                  {"simulation.substeps", "1"},
                                  {"simulation.cg_tolerance", "1e-9"},
                                  {"simulation.cg_max_iterations", "5000"}};
    if (std::string(scene) == "hanging") base.push_back({"cloth.grid", "[16, 16]"});
    std::vector<Override> factored = base;
    factored.push_back({"simulation.preconditioner", "cholesky"});
    Simulation jacobi(load_scene(scene, base)), cholesky(load_scene(scene, factored));
    long long jacobi_iterations = 0, cholesky_iterations = 0;
    for (int f = 0; f < 20; ++f) {
      jacobi.advance_frame();
      cholesky.advance_frame();
      jacobi_iterations += jacobi.stats().solver_iterations;
      cholesky_iterations += cholesky.stats().solver_iterations;
      EXPECT_TRUE(cholesky.stats().solver_converged) << scene << " frame " << f;
    }
    const State &a = jacobi.state(), &b = cholesky.state();
    double worst = 0.0;
    for (std::size_t i = 0; i < a.x.size(); ++i)
      worst = std::max(
          {worst, std::abs(a.x[i] - b.x[i]), std::abs(a.y[i] - b.y[i]), std::abs(a.z[i] - b.z[i])});
    EXPECT_LT(worst, 1e-6) << scene << ": m";
    EXPECT_LT(4 * cholesky_iterations, jacobi_iterations) << scene;
  }
}

TEST(ImplicitEuler, TheCliWarnsOnceAndMarksTheFramesInStatsCsv) {
  const std::string dir = scratch_dir("implicit_cap");
  const CliResult r =
      run_cli(fmt::format("run hanging --frames 3 --out {} --quiet --set cloth.grid=[8,8] --set "
                          "simulation.solver=implicit-euler --set simulation.substeps=1 --set "
                          "simulation.cg_max_iterations=2",
                          dir));
  ASSERT_EQ(r.code, 0) << r.output;
  const std::size_t warning = r.output.find("warning: frame ");
  ASSERT_NE(warning, std::string::npos) << r.output;
  EXPECT_EQ(warning, r.output.rfind("warning: frame ")) << "warned twice: " << r.output;
  EXPECT_NE(r.output.find("cg_max_iterations=8"), std::string::npos) << r.output;
  std::ifstream in(dir + "/stats.csv");
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line.substr(line.rfind(',') + 1), "solver_converged");
  int unconverged = 0;
  while (std::getline(in, line)) unconverged += line.substr(line.rfind(',') + 1) == "0";
  EXPECT_GT(unconverged, 0);
}

// The peer scene's sheet, stiff and coarse enough to show both failures of one linearised step
// a frame: the particles beside the pins fall freely in the first steps (the flat sheet has no
// stiffness across its plane), and those that reach the sphere within a step were pushed out
// alone by the collision stage, by up to a cell. Without strain limiting this reached 91 %
// strain at frame 7 (the landing) and 18 % before it.
TEST(ImplicitEuler, LandsOnTheSphereAtOneStepAFrameWithoutStretching) {
  Simulation sim(load_scene(
      "peer",
      {{"cloth.grid", "[48, 48]"}, {"material.stretch", "40000"}, {"simulation.substeps", "1"}}));
  ASSERT_EQ(sim.resolved().substeps, 1);
  double worst = 0.0, lowest = 1.0;
  for (int f = 0; f < 30; ++f) {
    sim.advance_frame();
    worst = std::max(worst, sim.stats().max_strain);
    EXPECT_EQ(sim.stats().collider_penetrations, 0u) << "frame " << f + 1;
  }
  for (double y : sim.state().y) lowest = std::min(lowest, y);
  EXPECT_LT(lowest, 0.25) << "the sheet has not reached the sphere";  // its top is at 0.305 m
  EXPECT_LT(worst, 0.04);
}

}  // namespace
}  // namespace drape::test
