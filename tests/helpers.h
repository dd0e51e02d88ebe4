// Shared helpers for the tests: small hand-built models and the CLI runner.
#pragma once

#include <drape/drape.h>
#include <drape/lab.h>

#include "solvers/solver.h"

#include <fmt/format.h>
#include <sys/wait.h>
#include <array>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

namespace drape::test {

// True in the AddressSanitizer build, where the heaviest whole-scene tests run on smaller
// grids (they run at full size in the release build).
#ifdef DRAPE_SANITIZED
inline constexpr bool kSanitized = true;
#else
inline constexpr bool kSanitized = false;
#endif

// Particles at the given positions with the given masses; `fixed` ones get inverse mass 0.
inline Model particles_model(const std::vector<Vec3>& positions, double mass) {
  Model m;
  m.particle_count = positions.size();
  for (const Vec3& p : positions) {
    m.rest_x.push_back(p.x());
    m.rest_y.push_back(p.y());
    m.rest_z.push_back(p.z());
    m.mass.push_back(mass);
    m.area.push_back(0.0);
    m.u.push_back(0.0);
    m.v.push_back(0.0);
  }
  m.total_mass = mass * double(positions.size());
  return m;
}

inline void add_test_spring(Model& m, int a, int b, double rest, double k, double c = 0.0) {
  m.springs.a.push_back(a);
  m.springs.b.push_back(b);
  m.springs.rest.push_back(rest);
  m.springs.stiffness.push_back(k);
  m.springs.damping.push_back(c);
  m.springs.kind.push_back(SpringKind::kStructural);
}

struct Integration {
  Model model;
  State state;
  StepContext ctx;
  Kinematics kinematics;  // none: the tests hold particles by inverse mass 0
  std::unique_ptr<Solver> solver;

  Integration(Model m, const std::string& solver_name, double dt, Vec3 gravity,
              const SolverOptions& options = {})
      : model(std::move(m)),
        state(State::from_model(model)),
        solver(make_solver(solver_name, options)) {
    ctx.allocate(model);
    ctx.in.dt = dt;
    ctx.in.gravity = gravity;
    solver->prepare(model, kinematics, ctx);
  }
  void step() { solver->advance(model, state, ctx); }
};

struct CliResult {
  int code;
  std::string output;  // stdout and stderr together
};

// A shell command line, stdout and stderr together.
inline CliResult run_shell(const std::string& command_line) {
  const std::string command = command_line + " 2>&1";
  CliResult r{-1, ""};
  std::FILE* pipe = popen(command.c_str(), "r");
  if (!pipe) return r;
  std::array<char, 4096> buffer;
  while (std::fgets(buffer.data(), int(buffer.size()), pipe)) r.output += buffer.data();
  const int status = pclose(pipe);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

inline CliResult run_cli(const std::string& args) {
  return run_shell(std::string(DRAPE_CLI) + " " + args);
}

// A fresh, empty folder under the build tree for one test (never in the source tree, whatever
// the working directory).
inline std::string scratch_dir(const std::string& name) {
  const std::string dir = std::string(DRAPE_TEST_OUTPUT "/") + name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

}  // namespace drape::test
