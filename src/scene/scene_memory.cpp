// The memory a grid cloth's run will need, estimated at load against what the machine allows.
#include <drape/error.h>
#include <drape/solvers.h>

#include "io/toml_reader.h"
#include "scene/scene_sections.h"

#include <fmt/format.h>
#include <sys/resource.h>
#include <unistd.h>
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>

namespace drape::detail {

namespace {

// The memory a run may use: the least of the machine's physical memory, the process's address
// space and data limits (ulimit -v / -d), the cgroup's memory.max (a container's limit) and
// DRAPE_MEMORY_LIMIT (bytes; a cap of the user's, also how the tests inject a small one).
double memory_limit() {
  double limit = double(sysconf(_SC_PHYS_PAGES)) * double(sysconf(_SC_PAGE_SIZE));
  if (!(limit > 0.0)) limit = INFINITY;  // unknown: no limit of the machine's
  for (int resource : {RLIMIT_AS, RLIMIT_DATA}) {
    rlimit r{};
    if (getrlimit(resource, &r) == 0 && r.rlim_cur != RLIM_INFINITY)
      limit = std::min(limit, double(r.rlim_cur));
  }
  if (std::ifstream cgroup("/sys/fs/cgroup/memory.max"); cgroup) {
    double bytes = 0.0;
    if (cgroup >> bytes && bytes > 0.0) limit = std::min(limit, bytes);  // "max": no limit
  }
  if (const char* cap = std::getenv("DRAPE_MEMORY_LIMIT")) {
    char* end = nullptr;
    const double bytes = std::strtod(cap, &end);
    if (end != cap && *end == '\0' && bytes > 0.0) limit = std::min(limit, bytes);
  }
  return limit;
}

// What a grid cloth's run will hold, estimated up front so that a grid too large for the
// machine is refused at its key, not ended by std::bad_alloc a minute in: the solver's bytes
// per particle (SolverTraits::bytes_per_particle, measured as the growth of a one-frame run's
// peak resident set between grids), plus self-collision's candidate structures, measured the
// same way. A 4096^2 grid is about 25 GB with the explicit solvers.
constexpr double kSelfCollisionBytes = 450.0;

std::string bytes_text(double bytes) {
  return bytes >= 1e9 ? fmt::format("{:.1f} GB", bytes / 1e9)
                      : fmt::format("{:.0f} MB", bytes / 1e6);
}

}  // namespace

void check_grid_memory(const toml::table& root, const Settings& s) {
  if (!s.cloth.is_grid()) return;
  const double particles = double(s.cloth.nu) * double(s.cloth.nv);
  const std::string& solver = s.simulation.solver;
  const SolverTraits* traits = find_solver(solver);
  if (traits == nullptr) return;  // refused at simulation.solver
  double per_particle = traits->bytes_per_particle;
  if (s.collision.self) per_particle += kSelfCollisionBytes;
  const double estimate = particles * per_particle, limit = memory_limit();
  if (estimate <= limit) return;
  TableReader r(section_table(root, "cloth", s.source), "cloth", s.source);
  r.fail("grid", fmt::format("a {} x {} grid ({} particles, solver {}{}) needs about "
                             "{}, more than the {} this machine allows (physical "
                             "memory, ulimit, cgroup or DRAPE_MEMORY_LIMIT); use a smaller grid",
                             s.cloth.nu, s.cloth.nv, std::size_t(particles), solver,
                             s.collision.self ? ", self-collision" : "", bytes_text(estimate),
                             bytes_text(limit)));
}

}  // namespace drape::detail
