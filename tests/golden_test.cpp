// Golden hashes: every built-in scene with every solver, on one thread and on two, two frames,
// hashed bit for bit (positions and velocities) and compared with tests/data/golden-hashes.txt.
// A change that moves code without changing the physics keeps every line; a change that means
// to change results regenerates the file, in a commit that says why:
//   DRAPE_UPDATE_GOLDEN=1 build/tests/drape_tests --gtest_filter='Golden.*'
// Release build only: the sanitizer build checks memory, not bits.
#include "helpers.h"

#include <gtest/gtest.h>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

namespace drape::test {
namespace {

constexpr const char* kGoldenFile = DRAPE_SOURCE_DIR "/tests/data/golden-hashes.txt";
constexpr int kFrames = 2;

// FNV-1a over the bytes of the state's arrays.
std::uint64_t state_hash(const State& s) {
  std::uint64_t h = 1469598103934665603ull;
  for (const std::vector<double>* v : {&s.x, &s.y, &s.z, &s.vx, &s.vy, &s.vz})
    for (double d : *v) {
      unsigned char bytes[sizeof d];
      std::memcpy(bytes, &d, sizeof d);
      for (unsigned char b : bytes) h = (h ^ b) * 1099511628211ull;
    }
  return h;
}

// "scene solver threads hash", or the error kind for a scene that refuses the solver (inf
// stiffness without constraints) or blows up with it at the scene's step.
std::string golden_line(const std::string& scene, const std::string& solver, int threads) {
  std::string result;
  try {
    Simulation sim(load_scene(
        scene, {{"simulation.solver", solver}, {"simulation.threads", std::to_string(threads)}}));
    for (int f = 0; f < kFrames; ++f) sim.advance_frame();
    result = fmt::format("{:016x}", state_hash(sim.state()));
  } catch (const Error& e) {
    result = e.kind() == ErrorKind::kBlowUp ? "blows-up" : "refused";
  }
  return fmt::format("{} {} {} {}", scene, solver, threads, result);
}

TEST(Golden, EverySceneWithEverySolverKeepsItsBits) {
  if (kSanitized) GTEST_SKIP() << "release build only";
  std::string lines;
  for (const BuiltinScene& scene : builtin_scenes())
    for (const std::string& solver : solver_names())
      for (int threads : {1, 2}) lines += golden_line(scene.name, solver, threads) + "\n";
  if (std::getenv("DRAPE_UPDATE_GOLDEN")) {
    std::ofstream(kGoldenFile) << lines;
    GTEST_SKIP() << "wrote " << kGoldenFile;
  }
  std::ifstream in(kGoldenFile);
  ASSERT_TRUE(in) << kGoldenFile << " is missing";
  std::stringstream expected;
  expected << in.rdbuf();
  std::istringstream want(expected.str()), got(lines);
  for (;;) {
    std::string a, b;
    const bool more_want = bool(std::getline(want, a)), more_got = bool(std::getline(got, b));
    if (!more_want && !more_got) break;
    EXPECT_EQ(b, a) << "a result changed; if that is meant, regenerate " << kGoldenFile
                    << " (tests/golden_test.cpp's first lines say how) in a commit that says why";
  }
}

}  // namespace
}  // namespace drape::test
