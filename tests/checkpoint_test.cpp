// Checkpoints and resumed runs (src/sim/checkpoint.cpp, drape run --resume): a run killed at a
// random frame and resumed ends with the same bytes as one never stopped, and a checkpoint that
// is corrupt, truncated or another run's is refused.
#include "helpers.h"

#include <drape/error.h>

#include <gtest/gtest.h>
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <functional>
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

// Every file under `dir` (render/ too), by path relative to it.
std::vector<std::string> folder_files(const std::string& dir) {
  std::vector<std::string> files;
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir))
    if (e.is_regular_file()) files.push_back(std::filesystem::relative(e.path(), dir).string());
  std::sort(files.begin(), files.end());
  return files;
}

// Runs `run` (a drape command line without -o) into `dir` and kills it (SIGKILL) once frame
// `kill_at` is on disk; false if it ended first.
bool run_and_kill(const std::string& run, const std::string& dir, int kill_at, int frames) {
  const CliResult k = run_shell(fmt::format(
      "{} -o {} & pid=$!; for i in $(seq 60000); do [ -f {}/frame_{:04d}.obj ] && break; "
      "sleep 0.002; done; kill -9 $pid; wait $pid; echo killed",
      run, dir, dir, kill_at));
  EXPECT_NE(k.output.find("killed"), std::string::npos) << k.output;
  return !std::filesystem::exists(fmt::format("{}/frame_{:04d}.obj", dir, frames));
}

// Every solver on a contact (drape), a self-collision (fold) and a tearing (rip) scene, with
// every cache format and a checkpoint every 4 frames: killed at a random frame past the first
// checkpoint and resumed, the folder ends with the same files, byte for byte, as the run that
// was never stopped (stats.csv less its timing). One case renders: --render and
// --checkpoint-every are the run's, recorded in run.toml, so its pictures and video are whole.
TEST(Resume, EverySolverKilledAndResumedGivesTheSameFolder) {
  std::mt19937 random(std::random_device{}());
  const int frames = 16, every = 4;
  for (const char* scene : {"drape", "fold", "rip"})
    for (const std::string& solver : solver_names()) {
      if (kSanitized && solver != "projective" && solver != "xpbd") continue;  // release: all
      const bool render = std::string(scene) == "rip" && solver == "xpbd";
      const int kill_at = std::uniform_int_distribution<int>(every + 1, frames - 6)(random);
      SCOPED_TRACE(fmt::format("{} with {}, killed after frame {}", scene, solver, kill_at));
      const std::string whole = scratch_dir("resume_all_whole"),
                        killed = scratch_dir("resume_all_killed");
      const std::string run = fmt::format(
          "{} run {} -n {} --checkpoint-every {} -q --set cloth.grid=[12,12] --set "
          "simulation.solver={} --format obj,pc2,mdd,glb,usda{}",
          DRAPE_CLI, scene, frames, every, solver, render ? " --render" : "");
      const CliResult w = run_shell(fmt::format("{} -o {}", run, whole));
      if (w.code == 4) continue;  // explicit Euler blows up at the scene's step: nothing to resume
      ASSERT_EQ(w.code, 0) << w.output;
      if (!run_and_kill(run, killed, kill_at, frames)) {
        ADD_FAILURE() << "the run ended before it was killed";
        continue;
      }
      EXPECT_TRUE(std::filesystem::exists(killed + "/cloth.spool.part"));
      const CliResult r = run_shell(fmt::format("{} run --resume {} -q", DRAPE_CLI, killed));
      ASSERT_EQ(r.code, 0) << r.output;
      const std::vector<std::string> files = folder_files(whole);
      ASSERT_EQ(folder_files(killed), files);
      if (render) {
        EXPECT_TRUE(std::count(files.begin(), files.end(), "video.mp4"));
      }
      for (const std::string& f : files)
        if (f == "stats.csv")
          EXPECT_EQ(physics_columns(killed + "/" + f), physics_columns(whole + "/" + f));
        else
          EXPECT_TRUE(file_text(killed + "/" + f) == file_text(whole + "/" + f)) << f;
    }
}

// The folder must be the checkpoint's: with a file of it deleted, cut, replaced by junk or by
// another frame, or the checkpoint copied from a later run, resuming would leave a folder no
// run made. Each is refused (exit 2) with the file named, and nothing in the folder changes.
TEST(Resume, AFolderThatIsNotTheCheckpointsIsRefusedUntouched) {
  const std::string base = scratch_dir("resume_folder");
  const std::string run =
      "run notch -n 14 --checkpoint-every 5 -q --set cloth.grid=[10,10] --set "
      "simulation.solver=xpbd";
  const std::string done = base + "/done";
  ASSERT_EQ(run_cli(fmt::format("{} -o {}", run, done)).code, 0);
  ASSERT_TRUE(std::filesystem::exists(done + "/tears.csv"));
  struct Case {
    const char* what;
    std::function<void(const std::string&)> spoil;
    const char* named;  // the file the message names
  };
  namespace fs = std::filesystem;
  const auto cut_rows = [](const std::string& path, std::size_t keep) {
    std::istringstream in(file_text(path));
    std::string out, line;
    for (std::size_t i = 0; i < keep && std::getline(in, line); ++i) out += line + "\n";
    std::ofstream(path, std::ios::binary) << out;
  };
  const std::vector<Case> cases = {
      {"stats.csv deleted", [](const std::string& d) { fs::remove(d + "/stats.csv"); },
       "stats.csv"},
      {"tears.csv deleted", [](const std::string& d) { fs::remove(d + "/tears.csv"); },
       "tears.csv"},
      {"reactions.csv cut", [&](const std::string& d) { cut_rows(d + "/reactions.csv", 4); },
       "reactions.csv"},
      {"a frame deleted", [](const std::string& d) { fs::remove(d + "/frame_0003.obj"); },
       "frame_0003.obj"},
      {"a frame of junk",
       [](const std::string& d) { std::ofstream(d + "/frame_0002.obj") << "junk\n"; },
       "frame_0002.obj"},
      {"the checkpoint's frame replaced",
       [](const std::string& d) {
         fs::copy_file(d + "/frame_0009.obj", d + "/frame_0010.obj",
                       fs::copy_options::overwrite_existing);
       },
       "frame_0010.obj"},
      {"a checkpoint from further on (frame 10 over a folder killed after frame 6)",
       [&](const std::string& d) {
         for (int f = 7; f <= 14; ++f) fs::remove(fmt::format("{}/frame_{:04d}.obj", d, f));
         cut_rows(d + "/stats.csv", 8);
       },
       "frame_0007.obj"}};
  for (const Case& c : cases) {
    SCOPED_TRACE(c.what);
    const std::string dir = base + "/spoilt";
    fs::remove_all(dir);
    fs::copy(done, dir, fs::copy_options::recursive);
    c.spoil(dir);
    std::vector<std::string> before;
    for (const std::string& f : folder_files(dir))
      before.push_back(f + ":" + file_text(dir + "/" + f));
    const CliResult r = run_cli(fmt::format("run --resume {}", dir));
    EXPECT_EQ(r.code, 2) << r.output;
    EXPECT_NE(r.output.find(c.named), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("cannot be resumed"), std::string::npos) << r.output;
    std::vector<std::string> after;
    for (const std::string& f : folder_files(dir))
      after.push_back(f + ":" + file_text(dir + "/" + f));
    EXPECT_TRUE(after == before) << "the folder changed";
  }
}

// The identity of a run is what its scene says, not only its name: an edit to the scene file
// between the kill and the resume is refused, naming both fingerprints; undone, it resumes.
TEST(Resume, AnEditedSceneFileIsRefused) {
  const std::string dir = scratch_dir("resume_edited");
  const std::string scene = dir + "/sheet.toml";
  const std::string text =
      "[cloth]\ngrid = [8, 8]\n[[pin]]\nselect = [\"corner:top-left\", \"corner:top-right\"]\n";
  std::ofstream(scene) << text;
  const CliResult r =
      run_cli(fmt::format("run {} -n 8 --checkpoint-every 3 -q -o {}/out", scene, dir));
  ASSERT_EQ(r.code, 0) << r.output;
  std::ofstream(scene) << text << "[simulation]\ngravity = [0, -3, 0]\n";
  const CliResult edited = run_cli(fmt::format("run --resume {}/out -q", dir));
  EXPECT_EQ(edited.code, 2) << edited.output;
  EXPECT_NE(edited.output.find("is not what it was when this run started"), std::string::npos)
      << edited.output;
  std::ofstream(scene) << text;
  const CliResult undone = run_cli(fmt::format("run --resume {}/out -q", dir));
  EXPECT_EQ(undone.code, 0) << undone.output;
}

// A folder is written by one drape at a time: while a run writes it, a second run (even with
// --force) and a resume are refused, and the first is left to finish.
TEST(Resume, AFolderBeingWrittenIsRefusedToASecondDrape) {
  const std::string dir = scratch_dir("resume_locked");
  const CliResult r = run_shell(fmt::format(
      "{0} run hanging -n 100000 --checkpoint-every 1 -q --set cloth.grid=[6,6] -o {1} & pid=$!; "
      "for i in $(seq 6000); do [ -f {1}/checkpoint.bin ] && break; sleep 0.01; done; "
      "{0} run hanging -n 2 -q --force -o {1} 2>&1; echo second=$?; "
      "{0} run --resume {1} -q 2>&1; echo resume=$?; kill -9 $pid; wait $pid; echo killed",
      DRAPE_CLI, dir));
  EXPECT_NE(r.output.find("second=3"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("resume=3"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("another drape is writing this folder"), std::string::npos) << r.output;
  EXPECT_TRUE(std::filesystem::exists(dir + "/frame_0001.obj"));  // the --force removed nothing
  const CliResult after = run_cli(fmt::format("run hanging -n 2 -q --force -o {}", dir));
  EXPECT_EQ(after.code, 0) << after.output;  // the lock went with the killed run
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

namespace drape::test {
namespace {

// A checkpoint that cannot be written stops the run after its frame is on disk: the message
// counts that frame among the complete ones (it said one fewer), and the caches written so far
// are assembled.
TEST(Resume, AFailedCheckpointCountsItsFrameAsComplete) {
  const std::string dir = scratch_dir("resume_failed_checkpoint");
  std::filesystem::create_directories(dir + "/checkpoint.bin/in-the-way");  // rename fails
  const CliResult r = run_cli(fmt::format(
      "run hanging -n 8 --checkpoint-every 3 -q --force --set cloth.grid=[6,6] --format obj,pc2 "
      "-o {} 2>&1",
      dir));
  EXPECT_EQ(r.code, 3) << r.output;
  EXPECT_NE(r.output.find("cannot write the checkpoint"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("frames 0 to 3 are complete"), std::string::npos) << r.output;
  EXPECT_TRUE(std::filesystem::exists(dir + "/frame_0003.obj"));
  EXPECT_TRUE(std::filesystem::exists(dir + "/cloth.pc2"));
}

}  // namespace
}  // namespace drape::test
