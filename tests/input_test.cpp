// Bad input of every kind is refused with where and what (exit status 2), never read past,
// never run as garbage; and nothing the user had is lost.
#include "helpers.h"

#include "collision/collider.h"
#include "collision/mesh_check.h"
#include "io/assets.h"
#include "io/obj_reader.h"

#include <gtest/gtest.h>
#include <chrono>
#include <fstream>
#include <limits>
#include <sstream>

namespace drape::test {
namespace {

namespace fs = std::filesystem;

// The message parse_obj gives for `text`, or "" when it reads.
std::string obj_error(const std::string& text) {
  try {
    (void)detail::parse_obj(text, "t.obj");
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kInput);
    return e.what();
  }
  return "";
}

// A closed tetrahedron (outward faces) whose first face is `first`.
std::string tetrahedron(const std::string& first = "f 1 3 2", const std::string& vertex = "0") {
  return "v " + vertex + " 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\n" + first +
         "\nf 1 2 4\nf 1 4 3\nf 2 3 4\n";
}

void write_text(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

TEST(ObjReader, RefusesATextureIndexPastTheVtList) {
  const std::string e = obj_error(tetrahedron("f 1/5 3/5 2/5"));
  EXPECT_NE(e.find("t.obj:5:"), std::string::npos) << e;
  EXPECT_NE(e.find("texture coordinate 5"), std::string::npos) << e;
  // One vt line: index 2 is past it, -2 counts back past it; index 1 and -1 read.
  EXPECT_NE(obj_error("vt 0 0\n" + tetrahedron("f 1/2 3/1 2/1")).find("t.obj:6:"),
            std::string::npos);
  EXPECT_NE(obj_error("vt 0 0\n" + tetrahedron("f 1/-2 3/1 2/1")).find("t.obj:6:"),
            std::string::npos);
  EXPECT_EQ(obj_error("vt 0.5 0.25\n" + tetrahedron("f 1/1 3/-1 2/1")), "");
  const detail::TriangleMesh m =
      detail::parse_obj("vt 0.5 0.25\n" + tetrahedron("f 1/1 3/1 2/1"), "t.obj");
  EXPECT_EQ(m.u[0], 0.5);
  EXPECT_EQ(m.v[0], 0.25);
}

TEST(ObjReader, RefusesAVertexOrNormalIndexPastItsList) {
  std::string e = obj_error(tetrahedron("f 1 3 9"));
  EXPECT_NE(e.find("t.obj:5:"), std::string::npos) << e;
  EXPECT_NE(e.find("vertex 9"), std::string::npos) << e;
  e = obj_error(tetrahedron("f 1 3 -5"));
  EXPECT_NE(e.find("vertex -5"), std::string::npos) << e;
  e = obj_error(tetrahedron("f 1 3 0"));
  EXPECT_NE(e.find("t.obj:5:"), std::string::npos) << e;
  e = obj_error("vn 0 0 1\n" + tetrahedron("f 1//2 3//1 2//1"));
  EXPECT_NE(e.find("t.obj:6:"), std::string::npos) << e;
  EXPECT_NE(e.find("normal 2"), std::string::npos) << e;
  EXPECT_EQ(obj_error("vn 0 0 1\n" + tetrahedron("f 1//1 3//1 2//1")), "");
  EXPECT_NE(obj_error(tetrahedron("f 1/1/1/1 3 2")).find("t.obj:5:"), std::string::npos);
}

// The reported repro, as a user meets it: a mesh collider whose face points past the vt list.
TEST(ObjReader, AMeshColliderWithATextureIndexPastTheVtListExitsWithStatus2) {
  const std::string dir = scratch_dir("obj_bad_vt");
  write_text(dir + "/t.obj", tetrahedron("f 1/5 3/5 2/5"));
  write_text(dir + "/s.toml",
             "[cloth]\ngrid = [10, 10]\n[[collider]]\ntype = \"mesh\"\nmesh = \"t.obj\"\n");
  const CliResult r = run_cli(fmt::format("info {}/s.toml", dir));
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("collider[0].mesh"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("t.obj:5:"), std::string::npos) << r.output;
}

TEST(ObjReader, RefusesNonFiniteAndAbsurdlyLargeCoordinates) {
  for (const char* bad : {"NaN", "nan", "inf", "-inf", "1e999", "1e300", "-2e6", "one"}) {
    const std::string e = obj_error(tetrahedron("f 1 3 2", bad));
    EXPECT_NE(e.find("t.obj:1:"), std::string::npos) << bad << ": " << e;
    EXPECT_NE(e.find(bad), std::string::npos) << bad << ": " << e;
    EXPECT_EQ(e.find("degenerate"), std::string::npos) << bad << ": " << e;
  }
  EXPECT_EQ(obj_error(tetrahedron()), "");
  EXPECT_EQ(obj_error(tetrahedron("f 1 3 2", "-1e5")), "");
  EXPECT_NE(obj_error("v 1 2\nv 0 0 0\nv 1 1 1\nf 1 2 3\n").find("t.obj:1:"), std::string::npos);
  EXPECT_NE(obj_error("vt nan 0\n" + tetrahedron()).find("t.obj:1:"), std::string::npos);
}

// The message read_obj_file gives for the file at `path`, named `who`, or "" when it reads; and
// in `seconds` how long it took.
std::string obj_file_error(const std::string& path, const std::string& who, double& seconds) {
  const auto begin = std::chrono::steady_clock::now();
  std::string message;
  try {
    (void)detail::read_obj_file(path, who);
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kInput);
    message = e.what();
  }
  seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
  return message;
}

// `truncate -s 3G big.obj`: all NUL bytes, no disk used. It was read whole (and copied) for a
// minute and more; it is refused before a byte is read, and one under the size limit at its
// first line.
TEST(ObjReader, RefusesASparse3GbFileWithinASecondNamingTheFile) {
  const std::string dir = scratch_dir("obj_sparse");
  const std::string big = dir + "/big.obj";
  std::ofstream(big).close();
  fs::resize_file(big, std::uintmax_t(3) << 30);
  double seconds = 0.0;
  std::string e = obj_file_error(big, "big.obj", seconds);
  EXPECT_LT(seconds, 1.0);
  EXPECT_NE(e.find("big.obj: 3 GiB, past the 1 GiB"), std::string::npos) << e;
  fs::resize_file(big, std::uintmax_t(900) << 20);  // under the limit: its first byte is NUL
  e = obj_file_error(big, "big.obj", seconds);
  EXPECT_LT(seconds, 1.0);
  EXPECT_NE(e.find("big.obj:1: a NUL byte"), std::string::npos) << e;
  // The same file as a scene's collider: exit status 2, naming the key and the file.
  write_text(dir + "/s.toml",
             "[cloth]\ngrid = [10, 10]\n[[collider]]\ntype = \"mesh\"\nmesh = \"big.obj\"\n");
  const auto begin = std::chrono::steady_clock::now();
  const CliResult r = run_cli(fmt::format("info {}/s.toml", dir));
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count(), 2.0);
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("collider[0].mesh"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("big.obj:1: a NUL byte"), std::string::npos) << r.output;
  fs::remove_all(dir);
}

TEST(ObjReader, RefusesBinaryDataLongLinesAndTextWithNoVertexAtTheirLine) {
  std::string e = obj_error(tetrahedron() + "# a comment\nf 1 2" + '\0' + " 3\n");
  EXPECT_NE(e.find("t.obj:10: a NUL byte"), std::string::npos) << e;
  e = obj_error(tetrahedron() + std::string(detail::kMaxObjLine + 1, 'x') + "\n");
  EXPECT_NE(e.find("t.obj:9: a line longer than 1 MiB"), std::string::npos) << e;
  EXPECT_EQ(obj_error(tetrahedron() + "# " + std::string(70000, 'x') + "\n"), "");
  e = obj_error(std::string(std::size_t(detail::kObjVertexWithin) + 1, '\n') + tetrahedron());
  EXPECT_NE(e.find("no vertex (v x y z) in the first 64 MiB"), std::string::npos) << e;
}

// The file is streamed in chunks, lines across their edges; it reads as its text does.
TEST(ObjReader, AFileReadsAsItsText) {
  const std::string path = std::string(DRAPE_SOURCE_DIR) + "/assets/table.obj";
  const detail::TriangleMesh a =
      detail::parse_obj(detail::read_asset(DRAPE_SOURCE_DIR, "assets/table.obj", "t"), "t.obj");
  const detail::TriangleMesh b = detail::read_obj_file(path, "t.obj");
  EXPECT_EQ(a.positions, b.positions);
  EXPECT_EQ(a.triangles, b.triangles);
  EXPECT_EQ(a.u, b.u);
  EXPECT_EQ(a.texcoords, b.texcoords);
  std::string text;  // lines that cross the 64 KiB chunks at every offset
  for (int i = 0; i < 20000; ++i)
    text +=
        fmt::format("v {} {} {}{}\n", i % 7, i % 5, i % 3, std::string(std::size_t(i % 13), ' '));
  text += "f 1 2 3\nf 20000 19999 -3";
  const std::string dir = scratch_dir("obj_chunks");
  write_text(dir + "/c.obj", text);
  const detail::TriangleMesh c = detail::parse_obj(text, "c.obj");
  const detail::TriangleMesh d = detail::read_obj_file(dir + "/c.obj", "c.obj");
  ASSERT_EQ(d.positions.size(), 20000u);
  EXPECT_EQ(c.positions, d.positions);
  EXPECT_EQ(d.positions[19999], Vec3(19999 % 7, 19999 % 5, 19999 % 3));
  EXPECT_EQ(c.triangles, d.triangles);
  EXPECT_EQ(d.triangles, (std::vector<std::int32_t>{0, 1, 2, 19999, 19998, 19997}));
}

// Every face wound clockwise seen from outside: closed, but inside out.
TEST(MeshCollider, RefusesAnInsideOutMeshSayingTheFacesAreWoundInward) {
  const std::string dir = scratch_dir("mesh_inside_out");
  write_text(dir + "/in.obj",
             "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 4 2\nf 1 3 4\nf 2 4 3\n");
  write_text(dir + "/out.obj", tetrahedron());
  const std::string scene = "[cloth]\ngrid = [10, 10]\n[[collider]]\ntype = \"mesh\"\nmesh = ";
  try {
    (void)load_scene_text(scene + "\"in.obj\"\n", "s.toml", "s", dir);
    FAIL() << "an inside-out mesh was accepted";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_EQ(e.kind(), ErrorKind::kInput);
    EXPECT_NE(what.find("s.toml:5:"), std::string::npos) << what;
    EXPECT_NE(what.find("collider[0].mesh"), std::string::npos) << what;
    EXPECT_NE(what.find("wound inward"), std::string::npos) << what;
    EXPECT_NE(what.find("reverse the vertex order"), std::string::npos) << what;
  }
  EXPECT_NO_THROW((void)load_scene_text(scene + "\"out.obj\"\n", "s.toml", "s", dir));
  // The collider itself checks too, and the shipped meshes are wound outward.
  const detail::TriangleMesh m =
      detail::parse_obj(detail::read_asset(dir, "in.obj", "t"), "in.obj");
  EXPECT_THROW(detail::MeshShape(m.positions, m.triangles, "in.obj"), Error);
  const detail::TriangleMesh table =
      detail::parse_obj(detail::read_asset(DRAPE_SOURCE_DIR, "assets/table.obj", "t"), "table.obj");
  EXPECT_NO_THROW(detail::check_closed_mesh(table.positions, table.triangles, "table.obj"));
}

// The message load_scene gives for a built-in scene with `overrides`, or "" when it loads.
std::string builtin_error(const std::string& scene, const std::vector<Override>& overrides) {
  try {
    (void)load_scene(scene, overrides);
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kInput);
    return e.what();
  }
  return "";
}

// 1e6 s at 2148 fps is 2.1e9 frames: past int, which wrapped to 1 frame.
TEST(SceneErrors, RefusesAFrameCountBeyondTheLimitWithTheKey) {
  const std::string e =
      builtin_error("hanging", {{"simulation.duration", "1e6"}, {"simulation.fps", "2148"}});
  EXPECT_NE(e.find("--set simulation.duration=1e6: simulation.duration"), std::string::npos) << e;
  EXPECT_NE(e.find("at most 10000000"), std::string::npos) << e;
  const CliResult r =
      run_cli("info hanging --set simulation.duration=1e6 --set simulation.fps=2148");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("frames"), std::string::npos) << r.output;
  SimulationSettings huge;
  huge.duration = 1e6;
  huge.fps = 10000;
  EXPECT_EQ(huge.frame_count(), std::numeric_limits<int>::max());  // clamped, never wrapped
  EXPECT_EQ(builtin_error("hanging", {{"simulation.duration", "1000"}}), "");
}

TEST(SceneErrors, AValueAbove1e300SaysTheRealRange) {
  const auto error = [](const std::string& text) {
    try {
      (void)load_scene_text(text, "bad.toml", "bad", "");
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  std::string e = error("[material]\ndensity = 1e308\n");
  EXPECT_NE(e.find("must be in (0, 1e+300] (got 1e+308)"), std::string::npos) << e;
  e = error("[material]\nstretch = 1e308\n");
  EXPECT_NE(e.find("must be in [0, 1e+300] or inf (got 1e+308)"), std::string::npos) << e;
  e = error("[cloth]\ncenter = [0, 1e308, 0]\n");
  EXPECT_NE(e.find("in [-1e+300, 1e+300]"), std::string::npos) << e;
  e = error("[material]\ndensity = inf\n");
  EXPECT_NE(e.find("must be finite and > 0 (got inf)"), std::string::npos) << e;
  e = error("[material]\ndensity = -0.2\n");
  EXPECT_NE(e.find("must be > 0 (got -0.2)"), std::string::npos) << e;  // as before
}

// The tear scene is progressive (strength, crack_speed); switching it to the threshold rule on
// the command line ignores those keys with one note instead of blaming a built-in line.
TEST(Tearing, AModelChosenByAnOverrideIgnoresTheOtherModelsKeysWithANote) {
  for (const std::vector<Override>& sets :
       {std::vector<Override>{{"tearing.model", "threshold"}, {"tearing.max_force", "1e12"}},
        std::vector<Override>{{"tearing.max_force", "1e12"}}}) {
    const Settings s = load_scene("tear", sets);
    EXPECT_EQ(s.tearing.model, TearingModel::kThreshold);
    EXPECT_EQ(s.tearing.max_force, 1e12);
  }
  // A key of the other model written on the command line is still refused.
  EXPECT_NE(builtin_error("tear", {{"tearing.max_force", "1e12"}, {"tearing.crack_speed", "1"}})
                .find("tearing.crack_speed"),
            std::string::npos);
  const std::string dir = scratch_dir("tear_threshold_override");
  const CliResult r = run_cli(
      fmt::format("run tear --frames 2 --set cloth.grid=[8,8] --set simulation.substeps=5 --set "
                  "tearing.model=threshold --set tearing.max_force=1e12 --quiet --out {}",
                  dir));
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("note: tearing.model = \"threshold\""), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("tearing.strength, tearing.crack_speed"), std::string::npos) << r.output;
  const std::size_t first = r.output.find("note:");
  EXPECT_EQ(r.output.find("note:", first + 1), std::string::npos) << r.output;  // once
}

TEST(Output, AFailedFrameWriteLeavesNoPartialFile) {
  const std::string dir = scratch_dir("output_failed_write");
  const Model m = build_model(load_scene("hanging", {{"cloth.grid", "[4, 3]"}}));
  // A folder where the frame should go: the write succeeds, the rename onto it fails.
  fs::create_directories(dir + "/frame_0001.obj/x");
  try {
    write_obj(dir + "/frame_0001.obj", m, State::from_model(m));
    FAIL() << "a frame was written over a folder";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kIo);
    EXPECT_NE(std::string(e.what()).find("frame_0001.obj"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(dir + "/frame_0001.obj.part"));
  fs::create_directories(dir + "/frame_0001.png/x");
  EXPECT_THROW(write_png_rgb(dir + "/frame_0001.png", Image{2, 2, std::vector<std::uint8_t>(12)}),
               Error);
  EXPECT_FALSE(fs::exists(dir + "/frame_0001.png.part"));
  fs::create_directories(dir + "/run.toml/x");
  EXPECT_THROW(write_run_record(dir + "/run.toml", RunRecord{}), Error);
  EXPECT_FALSE(fs::exists(dir + "/run.toml.part"));
}

const char* kTinyRun =
    "corner --frames 2 --set cloth.grid=[6,6] --set simulation.substeps=5 --set "
    "render.width=32 --set render.height=32 --quiet";

// run.toml says a billion frames; the folder holds three. render lists the folder.
TEST(Render, RenderListsTheFolderInsteadOfTryingEveryFrameNumber) {
  const std::string dir = scratch_dir("render_lists_folder");
  ASSERT_EQ(run_cli(fmt::format("run {} --out {}", kTinyRun, dir)).code, 0);
  std::ifstream in(dir + "/run.toml");
  std::stringstream text;
  text << in.rdbuf();
  std::string record = text.str();
  const std::size_t at = record.find("frames = 2");
  ASSERT_NE(at, std::string::npos) << record;
  record.replace(at, 10, "frames = 999999999");
  write_text(dir + "/run.toml", record);
  write_text(dir + "/frame_mine.obj", "not a frame");  // not frame_NNNN.obj: not read
  const auto begin = std::chrono::steady_clock::now();
  const CliResult r = run_cli(fmt::format("render {} --no-video", dir));
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_LT(seconds, 30.0);
  EXPECT_NE(r.output.find("rendering 3 frames"), std::string::npos) << r.output;
  EXPECT_TRUE(fs::exists(dir + "/render/frame_0002.png"));
}

// --force replaces what `drape run` writes (its list) and nothing else: not the lab's
// shadow.png or frame_rest.obj, not a frame_mine.obj.
TEST(Cli, ForceReplacesExactlyTheFilesRunWrites) {
  const std::string dir = scratch_dir("cli_force_exact");
  for (const char* mine : {"shadow.png", "frame_rest.obj", "frame_mine.obj", "notes.txt",
                           "frame_12.obj", "render/mine.png"}) {
    fs::create_directories(fs::path(dir + "/" + mine).parent_path());
    write_text(dir + "/" + mine, "mine");
  }
  for (const char* stale :
       {"frame_0099.obj", "frame_0003.obj.part", "video.mp4", "tears.csv", "render/frame_0007.png"})
    write_text(dir + "/" + stale, "stale");
  const CliResult refused = run_cli(fmt::format("run {} --out {}", kTinyRun, dir));
  EXPECT_NE(refused.code, 0);
  EXPECT_NE(refused.output.find("frame_NNNN.obj, stats.csv"), std::string::npos) << refused.output;
  const CliResult r = run_cli(fmt::format("run {} --out {} --force", kTinyRun, dir));
  ASSERT_EQ(r.code, 0) << r.output;
  for (const char* mine : {"shadow.png", "frame_rest.obj", "frame_mine.obj", "notes.txt",
                           "frame_12.obj", "render/mine.png"})
    EXPECT_TRUE(fs::exists(dir + "/" + mine)) << mine;
  for (const char* stale :
       {"frame_0099.obj", "frame_0003.obj.part", "video.mp4", "tears.csv", "render/frame_0007.png"})
    EXPECT_FALSE(fs::exists(dir + "/" + stale)) << stale;
  EXPECT_TRUE(fs::exists(dir + "/frame_0002.obj"));
  // The help says the same list.
  const CliResult help = run_cli("run --help");
  EXPECT_NE(help.output.find(
                "frame_NNNN.obj, stats.csv, reactions.csv, tears.csv, run.toml, preview.png,"),
            std::string::npos)
      << help.output;
}

// A grid whose estimate passes the memory limit (here a small one, injected) is refused at
// cloth.grid with the estimate and the limit, at once, with exit status 2.
TEST(SceneErrors, RefusesAGridLargerThanTheMemoryAllows) {
  const CliResult small = run_shell(
      fmt::format("DRAPE_MEMORY_LIMIT=10e6 {} info hanging --set cloth.grid=[200,200]", DRAPE_CLI));
  EXPECT_EQ(small.code, 2) << small.output;
  EXPECT_NE(small.output.find("--set cloth.grid=[200,200]: cloth.grid: a 200 x 200 grid"),
            std::string::npos)
      << small.output;
  EXPECT_NE(small.output.find("needs about 60 MB, more than the 10 MB"), std::string::npos)
      << small.output;
  EXPECT_EQ(run_shell(fmt::format("DRAPE_MEMORY_LIMIT=10e6 {} info hanging --set "
                                  "cloth.grid=[20,20]",
                                  DRAPE_CLI))
                .code,
            0);
}

}  // namespace
}  // namespace drape::test
