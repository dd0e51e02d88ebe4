// Peer benchmark: the same scene in Bullet's soft body (libbullet-dev 3.24) and in drape, in one
// process. A 1 m cloth (0.2 kg/m^2), two corners pinned, draping over a sphere of radius 0.3 at
// 60 Hz, for 3 s. Prints one Markdown table: ms/frame (median of the timed runs after a warm-up
// run), particles, links or springs, max and mean strain of the structural links, particles
// inside the sphere at the end, and drape/Bullet time ratios against both Bullet rows.
//
// The ns/solve column is ms/frame over the constraint (link or spring) solves a frame does:
// links x iterations x steps for Bullet, springs x sweeps x substeps for drape, all of each
// engine's work per frame included (prediction, contacts, damping).
//
//   drape_peer_bench [--grids 70,128,256] [--repeats 3] [--seconds 3] [--solvers xpbd,...]
//                    [--threads N]
#include <drape/drape.h>

#include <BulletSoftBody/btSoftBodyHelpers.h>
#include <BulletSoftBody/btSoftBodyRigidBodyCollisionConfiguration.h>
#include <BulletSoftBody/btSoftRigidDynamicsWorld.h>
#include <btBulletDynamicsCommon.h>
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace {

constexpr double kRadius = 0.3, kSize = 1.0, kDensity = 0.2, kClothHeight = 0.35;
constexpr int kFps = 60;
constexpr int kWarmupFrames = 10;  // the untimed first run: caches, page faults, thread start

struct Result {
  std::string name, settings;
  double ms = 0.0;
  std::size_t particles = 0, links = 0, inside = 0;
  double max_strain = 0.0, mean_strain = 0.0;
  double solves = 0.0;  // constraint solves per frame
  bool failed = false;
  std::string skipped;  // not run, and why
};

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// --- Bullet -------------------------------------------------------------------------------

struct BulletSettings {
  const char* label;
  int iterations;       // m_cfg.piterations
  int steps_per_frame;  // fixed substeps
  double voxel;         // sparse SDF voxel size (m)
};

Result run_bullet(int n, const BulletSettings& b, int frames, int repeats) {
  Result r;
  r.name = "Bullet";
  r.settings = b.label;
  std::vector<double> times;
  for (int rep = 0; rep <= repeats; ++rep) {  // rep 0 is the warm-up
    btSoftBodyRigidBodyCollisionConfiguration config;
    btCollisionDispatcher dispatcher(&config);
    btDbvtBroadphase broadphase;
    btSequentialImpulseConstraintSolver solver;
    btSoftRigidDynamicsWorld world(&dispatcher, &broadphase, &solver, &config);
    world.setGravity(btVector3(0, -9.81, 0));
    btSoftBodyWorldInfo& info = world.getWorldInfo();
    info.m_gravity = btVector3(0, -9.81, 0);
    info.m_sparsesdf.Initialize();
    info.m_sparsesdf.setDefaultVoxelsz(btScalar(b.voxel));
    info.m_sparsesdf.Reset();

    btSphereShape sphere_shape{btScalar(kRadius)};
    btDefaultMotionState motion(btTransform(btQuaternion::getIdentity(), btVector3(0, 0, 0)));
    btRigidBody sphere(btRigidBody::btRigidBodyConstructionInfo(0, &motion, &sphere_shape));
    world.addRigidBody(&sphere);

    const btScalar h = btScalar(0.5 * kSize), y = btScalar(kClothHeight);
    // Corners 00 and 10 (fixeds 1 + 2) are the pinned "top" edge's ends, at z = -0.5.
    btSoftBody* cloth =
        btSoftBodyHelpers::CreatePatch(info, btVector3(-h, y, -h), btVector3(h, y, -h),
                                       btVector3(-h, y, h), btVector3(h, y, h), n, n, 1 + 2, true);
    cloth->getCollisionShape()->setMargin(0.005f);
    cloth->m_cfg.piterations = b.iterations;
    cloth->m_cfg.kDF = 0.4f;
    cloth->setTotalMass(btScalar(kDensity * kSize * kSize));
    cloth->setMass(0, 0);
    cloth->setMass(n - 1, 0);
    world.addSoftBody(cloth);

    const auto begin = std::chrono::steady_clock::now();
    const int run = rep == 0 ? std::min(frames, kWarmupFrames) : frames;
    for (int f = 0; f < run; ++f)
      world.stepSimulation(btScalar(1.0 / kFps), b.steps_per_frame,
                           btScalar(1.0 / (kFps * b.steps_per_frame)));
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - begin).count();
    if (rep > 0) times.push_back(ms / frames);

    if (rep == repeats) {
      r.particles = std::size_t(cloth->m_nodes.size());
      r.links = std::size_t(cloth->m_links.size());
      r.solves = double(r.links) * b.iterations * b.steps_per_frame;
      double sum = 0.0;
      std::size_t structural = 0;
      for (int i = 0; i < cloth->m_links.size(); ++i) {
        const btSoftBody::Link& l = cloth->m_links[i];
        const double rest = l.m_rl;
        if (rest > 1.01 * kSize / (n - 1)) continue;  // diagonals: not structural
        const double strain = (l.m_n[0]->m_x - l.m_n[1]->m_x).length() / rest - 1.0;
        r.max_strain = std::max(r.max_strain, strain);
        sum += strain;
        ++structural;
      }
      r.mean_strain = structural ? sum / double(structural) : 0.0;
      for (int i = 0; i < cloth->m_nodes.size(); ++i) {
        const btVector3& x = cloth->m_nodes[i].m_x;
        if (!std::isfinite(x.x()) || !std::isfinite(x.y()) || !std::isfinite(x.z()))
          r.failed = true;
        if (x.length() < kRadius) ++r.inside;
      }
      // Non-finite positions mean it blew up; a finite result is reported however stretched
      // (Bullet's links can reach many times their length and come back).
      if (!std::isfinite(r.max_strain)) r.failed = true;
    }
    world.removeSoftBody(cloth);
    delete cloth;
    world.removeRigidBody(&sphere);
  }
  r.ms = median(times);
  return r;
}

// --- drape --------------------------------------------------------------------------------

struct DrapeSettings {
  const char* solver;
  int substeps, iterations;
  const char* stretch;  // N/m, or "inf"
  bool tethers = false;
  const char* skipped = nullptr;    // why this grid is not run (too slow to be worth timing)
  const char* precision = "float";  // xpbd's sweeps
};

int g_threads = 0;  // --threads: drape's worker threads (0 = all cores)

// The peer scene (scenes/peer.toml, the geometry Bullet's world is built with above) at grid n
// with the row's solver settings.
drape::Settings scene(int n, const DrapeSettings& d, double seconds) {
  const bool is_projective = !std::strcmp(d.solver, "projective");  // iterations: its own
  const auto text = [](auto v) { return fmt::format("{}", v); };
  return drape::load_scene("peer",
                           {{"simulation.duration", text(seconds)},
                            {"simulation.fps", text(kFps)},
                            {"simulation.substeps", text(d.substeps)},
                            {"simulation.iterations", text(is_projective ? 1 : d.iterations)},
                            {"simulation.pd_iterations", text(is_projective ? d.iterations : 10)},
                            {"simulation.solver", d.solver},
                            {"simulation.tethers", d.tethers ? "true" : "false"},
                            {"simulation.precision", d.precision},
                            {"simulation.threads", text(g_threads)},
                            {"cloth.grid", fmt::format("[{}, {}]", n, n)},
                            {"material.stretch", d.stretch}});
}

Result run_drape(int n, const DrapeSettings& d, int frames, int repeats, double seconds) {
  Result r;
  r.name = std::string("drape ") + d.solver;
  char label[128];
  std::snprintf(label, sizeof label, "%d substeps x %d it, stretch %s N/m%s%s", d.substeps,
                d.iterations, d.stretch, d.tethers ? ", tethers" : "",
                std::strcmp(d.solver, "xpbd") ? "" : (std::string(", ") + d.precision).c_str());
  r.settings = label;
  if (d.skipped) {
    r.skipped = d.skipped;
    return r;
  }
  std::vector<double> times;
  const drape::Settings s = scene(n, d, seconds);
  for (int rep = 0; rep <= repeats; ++rep) {
    drape::Simulation sim(s);
    const int run = rep == 0 ? std::min(frames, kWarmupFrames) : frames;
    const auto begin = std::chrono::steady_clock::now();
    try {
      for (int f = 0; f < run; ++f) sim.advance_frame();
    } catch (const drape::Error&) {
      r.failed = true;
      return r;
    }
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - begin).count();
    if (rep > 0) times.push_back(ms / frames);
    if (rep == repeats) {
      const drape::Model& m = sim.model();
      const drape::State& st = sim.state();
      r.particles = m.particle_count;
      r.links = m.springs.size();
      r.solves = double(r.links) * d.substeps * d.iterations;
      double sum = 0.0;
      std::size_t structural = 0;
      for (std::size_t e = 0; e < m.springs.size(); ++e) {
        if (m.springs.kind[e] != drape::SpringKind::kStructural) continue;
        const int a = m.springs.a[e], b = m.springs.b[e];
        const double len =
            std::sqrt(std::pow(st.x[a] - st.x[b], 2) + std::pow(st.y[a] - st.y[b], 2) +
                      std::pow(st.z[a] - st.z[b], 2));
        const double strain = len / m.springs.rest[e] - 1.0;
        r.max_strain = std::max(r.max_strain, strain);
        sum += strain;
        ++structural;
      }
      r.mean_strain = sum / double(structural);
      r.inside = sim.count_penetrations();
    }
  }
  r.ms = median(times);
  return r;
}

std::vector<int> parse_list(const char* text) {
  std::vector<int> out;
  for (const char* p = text; *p;) {
    out.push_back(std::atoi(p));
    while (*p && *p != ',') ++p;
    if (*p == ',') ++p;
  }
  return out;
}

struct Options {
  std::vector<int> grids = {70, 128, 256};
  std::string solvers;  // drape solvers to run (comma-separated; empty = all)
  int repeats = 3;
  double seconds = 3.0;
};

int usage(const char* what) {
  std::fprintf(stderr,
               "drape_peer_bench: %s\nusage: drape_peer_bench [--grids 70,128,256] [--repeats "
               "3] [--seconds 3]\n",
               what);
  return 2;
}

// 0, or usage()'s exit status when the arguments are wrong.
int parse_options(int argc, char** argv, Options& o) {
  for (int i = 1; i < argc; i += 2) {
    if (i + 1 >= argc) return usage("an option without its value");
    if (!std::strcmp(argv[i], "--grids"))
      o.grids = parse_list(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--repeats"))
      o.repeats = std::atoi(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--seconds"))
      o.seconds = std::atof(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--solvers"))
      o.solvers = std::string(",") + argv[i + 1] + ",";
    else if (!std::strcmp(argv[i], "--threads"))
      g_threads = std::atoi(argv[i + 1]);
    else
      return usage("unknown option");
  }
  if (o.grids.empty() || *std::min_element(o.grids.begin(), o.grids.end()) < 2 ||
      *std::max_element(o.grids.begin(), o.grids.end()) > 1024)
    return usage("--grids: sizes from 2 to 1024");
  if (o.repeats < 1 || o.repeats > 100) return usage("--repeats: from 1 to 100");
  if (g_threads < 0 || g_threads > 256) return usage("--threads: from 0 (all cores) to 256");
  if (!(o.seconds > 0.0 && o.seconds <= 60.0)) return usage("--seconds: more than 0, at most 60");
  return 0;
}

void print_header(const Options& o) {
  std::printf(
      "Peer benchmark: 1 m cloth, 0.2 kg/m^2, two corners pinned, over a sphere r = 0.3 m, "
      "60 Hz, %g s; ms/frame = median of %d runs after a %d-frame warm-up; strain of structural "
      "links "
      "at the end.\n\n",
      o.seconds, o.repeats, kWarmupFrames);
  std::printf(
      "| grid | engine | settings | ms/frame | ns/solve | particles | links/springs | max strain | "
      "mean strain | inside sphere | / Bullet default | / Bullet tuned |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|\n");
}

// One row of the table; `rows` holds the two Bullet rows first, for the ratios.
void print_row(int n, const Result& r, const std::vector<Result>& rows) {
  if (!r.skipped.empty()) {
    std::printf("| %d² | %s | %s | – | – | – | – | %s | – | – | – | – |\n", n, r.name.c_str(),
                r.settings.c_str(), r.skipped.c_str());
    return;
  }
  if (r.failed) {
    std::printf("| %d² | %s | %s | – | – | – | – | blew up | – | – | – | – |\n", n, r.name.c_str(),
                r.settings.c_str());
    return;
  }
  const auto ratio = [&](const Result& base) {
    return base.failed ? std::string("–") : std::to_string(r.ms / base.ms).substr(0, 5);
  };
  // Strains past 10 (a link 11 times its length) read better in three figures.
  char strain[64];
  std::snprintf(strain, sizeof strain, r.max_strain > 10.0 ? "%.3g" : "%.3f", r.max_strain);
  std::printf("| %d² | %s | %s | %.1f | %.2f | %zu | %zu | %s | %.4f | %zu | %s | %s |\n", n,
              r.name.c_str(), r.settings.c_str(), r.ms, 1e6 * r.ms / r.solves, r.particles, r.links,
              strain, r.mean_strain, r.inside, ratio(rows[0]).c_str(), ratio(rows[1]).c_str());
  std::fflush(stdout);
}

// Both Bullet rows and the drape solvers on an n x n grid.
void run_grid(int n, const Options& o, int frames) {
  const BulletSettings bullet_default{"default: 1 iteration, 1 step/frame, voxel 0.25 m", 1, 1,
                                      0.25};
  const BulletSettings bullet_tuned{"10 iterations, 4 steps/frame, voxel 0.025 m", 10, 4, 0.025};
  // Each solver at settings found to keep the structural links within 2 % with no particle
  // inside the sphere (bench/results/peer-dev-2core.md). The strain peaks at the pinned
  // corners, where a finite stiffness meets a point load: it grows with the grid, so the
  // force-based solvers' stretch modulus does too (10, 20, 40 kN/m at 70, 128, 256), the
  // implicit solver with its step shrinking as 1 / n beyond 70 (one step at 20 kN/m blows up
  // at 128 when the cloth lands, two at 40 kN/m at 256), symplectic Euler within its stability
  // limit (dt ~ h / sqrt(k)). XPBD is inextensible with tethers, one sweep per substep, the
  // substeps growing with the grid as Gauss-Seidel needs more sweeps on longer chains.
  const int scaled = drape::substeps_for_grid(drape::load_scene("report"), n);
  const int stiffening = (n + 69) / 70;
  const std::string stretch = std::to_string(10000 * stiffening);
  // The projective solver at one step a frame, twice that stretch (apps/drape/bench_scaling.cpp).
  const std::string projective_stretch = std::to_string(20000 * stiffening);
  const int symplectic_substeps = int(std::ceil(6.0 * std::sqrt(double(stiffening)) * scaled));
  const int xpbd_substeps = int(std::lround(60.0 * n / 70.0));
  const std::vector<DrapeSettings> drape_cases = {
      {"implicit-euler", std::max(1, n / 64), 1, stretch.c_str()},
      {"projective", 1, 10, projective_stretch.c_str()},
      {"xpbd", xpbd_substeps, 1, "inf", true},
      {"xpbd", xpbd_substeps, 1, "inf", true, nullptr, "double"},
      {"symplectic-euler", symplectic_substeps, 1, stretch.c_str(), false,
       n > 128 ? "not run: its stability limit needs over 2 000 substeps per frame here, "
                 "several seconds a frame"
               : nullptr},
  };
  std::vector<Result> rows = {run_bullet(n, bullet_default, frames, o.repeats),
                              run_bullet(n, bullet_tuned, frames, o.repeats)};
  for (const DrapeSettings& d : drape_cases)
    if (o.solvers.empty() || o.solvers.find(std::string(",") + d.solver + ",") != std::string::npos)
      rows.push_back(run_drape(n, d, frames, o.repeats, o.seconds));
  for (const Result& r : rows) print_row(n, r, rows);
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  if (const int status = parse_options(argc, argv, o)) return status;
  const int frames = std::max(1, int(std::lround(o.seconds * kFps)));
  print_header(o);
  for (int n : o.grids) run_grid(n, o, frames);
  return 0;
}
