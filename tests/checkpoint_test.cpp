// Checkpoints and resumed runs (src/sim/checkpoint.cpp, drape run --resume): a run killed at a
// random frame and resumed ends with the same bytes as one never stopped, and a checkpoint that
// is corrupt, truncated or another run's is refused.
#include "helpers.h"

#include <drape/error.h>

#include <gtest/gtest.h>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

namespace drape::test {
namespace {

std::string file_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// stats.csv without its step_ms column (a wall-clock timing).
std::string physics_columns(const std::string& path) {
  std::istringstream in(file_text(path));
  std::string out;
  for (std::string line; std::getline(in, line);) {
    std::size_t begin = 0;  // step_ms is column 13 (from 0); solver_converged follows it
    for (int c = 0; c < 13 && begin != std::string::npos; ++c) begin = line.find(',', begin) + 1;
    const std::size_t end = line.find(',', begin);
    out += line.substr(0, begin) + (end == std::string::npos ? "" : line.substr(end + 1)) + "\n";
  }
  return out;
}

struct ResumeCase {
  const char* what;
  std::string args;  // scene and overrides
  int frames, every;
};

TEST(Resume, AKilledRunResumesToTheSameBytes) {
  const std::vector<ResumeCase> cases = {
      {"progressive tearing (rip)", "rip --set cloth.grid=[21,21]", 40, 5},
      {"self-collision (fold)", "fold --set cloth.grid=[21,21]", 30, 5},
      {"implicit Euler on the sphere (drape)",
       "drape --set cloth.grid=[21,21] --set simulation.solver=implicit-euler", 24, 4}};
  std::mt19937 random(std::random_device{}());
  for (const ResumeCase& c : cases) {
    const int kill_at = std::uniform_int_distribution<int>(c.every + 1, c.frames - 4)(random);
    SCOPED_TRACE(fmt::format("{}, killed after frame {}", c.what, kill_at));
    const std::string whole = scratch_dir("resume_whole"), killed = scratch_dir("resume_killed");
    const std::string run = fmt::format("{} run {} -n {} --checkpoint-every {} -q", DRAPE_CLI,
                                        c.args, c.frames, c.every);
    const CliResult w = run_shell(fmt::format("{} -o {}", run, whole));
    ASSERT_EQ(w.code, 0) << w.output;
    // Killed (SIGKILL) once frame kill_at is on disk; the wait is bounded.
    const CliResult k = run_shell(fmt::format(
        "{} -o {} & pid=$!; for i in $(seq 12000); do [ -f {}/frame_{:04d}.obj ] && break; "
        "sleep 0.01; done; kill -9 $pid; wait $pid; echo killed",
        run, killed, killed, kill_at));
    ASSERT_NE(k.output.find("killed"), std::string::npos) << k.output;
    ASSERT_FALSE(std::filesystem::exists(fmt::format("{}/frame_{:04d}.obj", killed, c.frames)))
        << "the run ended before it was killed";
    const CliResult r = run_shell(fmt::format("{} run --resume {} -q", DRAPE_CLI, killed));
    ASSERT_EQ(r.code, 0) << r.output;
    for (int f = 0; f <= c.frames; ++f) {
      const std::string name = fmt::format("/frame_{:04d}.obj", f);
      ASSERT_EQ(file_text(killed + name), file_text(whole + name)) << name;
    }
    EXPECT_EQ(physics_columns(killed + "/stats.csv"), physics_columns(whole + "/stats.csv"));
    EXPECT_EQ(file_text(killed + "/reactions.csv"), file_text(whole + "/reactions.csv"));
    if (std::filesystem::exists(whole + "/tears.csv")) {
      EXPECT_EQ(file_text(killed + "/tears.csv"), file_text(whole + "/tears.csv"));
    }
  }
}

TEST(Resume, AFolderWithoutACheckpointIsRefused) {
  const std::string dir = scratch_dir("resume_none");
  ASSERT_EQ(run_cli(fmt::format("run hanging -n 2 --set cloth.grid=[8,8] -o {} -q", dir)).code, 0);
  const CliResult r = run_cli(fmt::format("run --resume {}", dir));
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("checkpoint.bin"), std::string::npos) << r.output;
  const CliResult mixed = run_cli(fmt::format("run hanging --resume {}", dir));
  EXPECT_EQ(mixed.code, 2) << mixed.output;
}

Settings small_hanging(int grid) {
  return load_scene("hanging", {{"cloth.grid", fmt::format("[{0}, {0}]", grid)}});
}

// The message of the Error(kInput) that reading throws, or "" if it reads.
std::string refusal(Simulation& sim, const std::string& path, const std::string& identity) {
  try {
    sim.read_checkpoint(path, identity);
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kInput) << e.what();
    return e.what();
  }
  return "";
}

TEST(Checkpoint, RestoresTheStateAndRefusesACorruptTruncatedOrForeignFile) {
  const std::string path = scratch_dir("checkpoint") + "/checkpoint.bin";
  Simulation sim(small_hanging(9));
  for (int f = 0; f < 3; ++f) sim.advance_frame();
  sim.write_checkpoint(path, "hanging");
  Simulation same(small_hanging(9));
  EXPECT_EQ(refusal(same, path, "hanging"), "");
  EXPECT_EQ(same.state().x, sim.state().x);
  EXPECT_EQ(same.state().vy, sim.state().vy);
  EXPECT_EQ(same.frame(), 3);

  Simulation fresh(small_hanging(9));
  EXPECT_NE(refusal(fresh, path, "tear").find("another run"), std::string::npos);
  Simulation other(small_hanging(10));
  EXPECT_NE(refusal(other, path, "hanging").find("another size"), std::string::npos);

  const std::string bytes = file_text(path);
  std::string flipped = bytes;
  flipped[bytes.size() / 2] ^= 0x20;
  std::ofstream(path + ".flipped", std::ios::binary) << flipped;
  EXPECT_NE(refusal(fresh, path + ".flipped", "hanging").find("checksum"), std::string::npos);
  std::ofstream(path + ".short", std::ios::binary) << bytes.substr(0, bytes.size() - 100);
  EXPECT_NE(refusal(fresh, path + ".short", "hanging").find("truncated"), std::string::npos);
  std::ofstream(path + ".text", std::ios::binary) << "frame,time\n0,0\n";
  EXPECT_NE(refusal(fresh, path + ".text", "hanging").find("not a drape checkpoint"),
            std::string::npos);
}

// Every solver on each kind of scene (contact, self-collision, progressive tearing, pins): some
// frames, a checkpoint, three more, against a fresh simulation that reads the checkpoint and
// takes the same three frames. What a solver carries from step to step (implicit Euler's
// contact state, the projective solver's last iterate) must be in the checkpoint for the same
// bits. The sheet on the sphere at 30^2, checkpointed at frame 30 once it lies there, is where
// a resumed projective run without its last iterate parted (at 16^2 or 20^2 it does not).
TEST(Checkpoint, EverySolverResumesToTheSameBits) {
  struct Case {
    const char* scene;
    std::vector<Override> sets;
    int frames;  // before the checkpoint
  };
  const std::vector<Case> scenes = {
      {"drape", {{"cloth.grid", "[30, 30]"}, {"collision.self", "false"}}, 30},
      {"fold", {{"cloth.grid", "[12, 12]"}}, 3},
      {"rip", {{"cloth.grid", "[11, 11]"}}, 3},
      {"hanging", {{"cloth.grid", "[9, 9]"}}, 3}};
  const std::string path = scratch_dir("checkpoint_solvers") + "/checkpoint.bin";
  for (const auto& [scene, base, frames] : scenes)
    for (const std::string& solver : solver_names()) {
      if (kSanitized && frames > 3 && solver != "projective") continue;  // release: all of them
      SCOPED_TRACE(fmt::format("{} with {}", scene, solver));
      std::vector<Override> sets = base;
      sets.push_back({"simulation.solver", solver});
      const Settings settings = load_scene(scene, sets);
      Simulation whole(settings);
      try {
        for (int f = 0; f < frames; ++f) whole.advance_frame();
        whole.write_checkpoint(path, scene);
        for (int f = 0; f < 3; ++f) whole.advance_frame();
      } catch (const Error& e) {
        ASSERT_EQ(e.kind(), ErrorKind::kBlowUp) << e.what();
        continue;  // explicit Euler at the scene's step: nothing to resume
      }
      Simulation resumed(settings);
      resumed.read_checkpoint(path, scene);
      for (int f = 0; f < 3; ++f) resumed.advance_frame();
      EXPECT_EQ(resumed.frame(), whole.frame());
      EXPECT_EQ(resumed.state().x, whole.state().x);
      EXPECT_EQ(resumed.state().y, whole.state().y);
      EXPECT_EQ(resumed.state().vz, whole.state().vz);
      EXPECT_EQ(resumed.tears().size(), whole.tears().size());
    }
}

// The checkpoint must be one of this run's: past the frames run.toml records, it is another
// run's (copied in, or the record edited), and resuming would write frames the run never had.
TEST(Resume, ACheckpointPastTheRecordedFramesOrAnEmptyFolderNameIsRefused) {
  const std::string dir = scratch_dir("resume_past");
  const CliResult r = run_cli(
      fmt::format("run hanging -n 6 --checkpoint-every 4 -q --set cloth.grid=[6,6] -o {}", dir));
  ASSERT_EQ(r.code, 0) << r.output;
  std::string record = file_text(dir + "/run.toml");
  const std::size_t at = record.find("frames = 6");
  ASSERT_NE(at, std::string::npos) << record;
  record.replace(at, 10, "frames = 3");
  std::ofstream(dir + "/run.toml") << record;
  const CliResult past = run_cli(fmt::format("run --resume {}", dir));
  EXPECT_EQ(past.code, 2) << past.output;
  EXPECT_NE(past.output.find("past the 3 frames its run.toml records"), std::string::npos)
      << past.output;
  const CliResult empty = run_cli("run --resume ''");
  EXPECT_EQ(empty.code, 2) << empty.output;
  EXPECT_NE(empty.output.find("the folder's name is empty"), std::string::npos) << empty.output;
}

// Whole-number options say their bound plainly, not CLI11's range up to the largest double.
TEST(Cli, ANegativeCountSaysItsBound) {
  const CliResult every = run_cli("run hanging --checkpoint-every -1");
  EXPECT_EQ(every.code, 2);
  EXPECT_NE(every.output.find("must be at least 0, not -1"), std::string::npos) << every.output;
  EXPECT_EQ(every.output.find("1797693"), std::string::npos) << every.output;
  const CliResult frames = run_cli("run hanging --frames 0");
  EXPECT_EQ(frames.code, 2);
  EXPECT_NE(frames.output.find("must be at least 1, not 0"), std::string::npos) << frames.output;
  const CliResult text = run_cli("run hanging --frames ten");
  EXPECT_EQ(text.code, 2);
  EXPECT_NE(text.output.find("'ten' is not a whole number"), std::string::npos) << text.output;
}

}  // namespace
}  // namespace drape::test
