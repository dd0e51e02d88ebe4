// The animation caches (src/output/cache*.cpp): each format written and read back by a reader of
// its own here (PC2, MDD and USDA by hand, glTF by tinygltf), with a tear and a moving collider;
// the run and export commands end to end.
#include <drape/drape.h>

#include "helpers.h"

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <bit>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#ifdef DRAPE_HAVE_TINYGLTF
#include <tiny_gltf.h>
#endif

namespace drape::test {
namespace {

namespace fs = std::filesystem;

// Three frames of a quad (4 vertices, 2 triangles) that tears at frame 2: vertex 4 splits off
// vertex 1 and takes the second triangle. A box-like collider moves, a ground stays.
struct Frames {
  std::vector<std::vector<Vec3>> positions;
  std::vector<std::vector<std::int32_t>> triangles;
  std::vector<std::vector<CacheMesh>> colliders;
  // Frame f's cloth as every format must give it: 5 vertices, vertex 4 at vertex 1 before it
  // exists.
  std::vector<float> expected(std::size_t f) const {
    std::vector<float> out;
    for (const Vec3& p : positions[f])
      out.insert(out.end(), {float(p.x()), float(p.y()), float(p.z())});
    if (positions[f].size() == 4) out.insert(out.end(), out.begin() + 3, out.begin() + 6);
    return out;
  }
};

Frames make_frames() {
  Frames fr;
  for (int f = 0; f < 3; ++f) {
    const double y = 1.0 - 0.1 * f;
    std::vector<Vec3> p = {{0, y, 0}, {1, y, 0}, {0, y, 1}, {1, y - 0.01 * f, 1}};
    std::vector<std::int32_t> t = {0, 2, 1, 1, 2, 3};
    if (f == 2) p.push_back({1.02, y, 0.0}), t = {0, 2, 1, 4, 2, 3};
    fr.positions.push_back(p);
    fr.triangles.push_back(t);
    CacheMesh moving{"collider_0", {0, 0, 0, 1, 0, 0, 0, 1, float(f)}, {0, 1, 2}};
    CacheMesh ground{"ground_0", {-2, 0, -2, 2, 0, -2, 2, 0, 2}, {0, 2, 1}};
    fr.colliders.push_back({moving, ground});
  }
  return fr;
}

std::string write_all(const std::string& name, const Frames& fr) {
  const std::string dir = scratch_dir(name);
  CacheWriter w(dir, {CacheFormat::kPc2, CacheFormat::kMdd, CacheFormat::kGlb, CacheFormat::kUsda},
                60.0);
  for (std::size_t f = 0; f < fr.positions.size(); ++f)
    w.add_frame(double(f) / 60.0, fr.positions[f], fr.triangles[f], {}, fr.colliders[f]);
  EXPECT_EQ(w.finish().size(), 4u);
  EXPECT_FALSE(fs::exists(fs::path(dir) / "cloth.spool.part"));
  return dir;
}

std::string read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

std::uint32_t at_word(const std::string& bytes, std::size_t offset) {
  std::uint32_t u;
  std::memcpy(&u, bytes.data() + offset, 4);
  return u;
}

template <class T>
T at(const std::string& bytes, std::size_t offset, bool big_endian = false) {
  std::uint32_t u;
  std::memcpy(&u, bytes.data() + offset, 4);
  if (big_endian) u = (u >> 24) | ((u >> 8) & 0xff00u) | ((u << 8) & 0xff0000u) | (u << 24);
  return std::bit_cast<T>(u);
}

TEST(Cache, Pc2RoundTrips) {
  const Frames fr = make_frames();
  const std::string b = read_bytes(write_all("cache_pc2", fr) + "/cloth.pc2");
  ASSERT_EQ(b.substr(0, 12), std::string("POINTCACHE2\0", 12));
  EXPECT_EQ(at<std::int32_t>(b, 12), 1);
  ASSERT_EQ(at<std::int32_t>(b, 16), 5);  // the final vertex count from the first frame
  EXPECT_EQ(at<float>(b, 24), 1.0f);
  ASSERT_EQ(at<std::int32_t>(b, 28), 3);
  ASSERT_EQ(b.size(), 32u + 3 * 5 * 12);
  for (std::size_t f = 0; f < 3; ++f) {
    const std::vector<float> e = fr.expected(f);
    for (std::size_t i = 0; i < e.size(); ++i)
      ASSERT_EQ(at<float>(b, 32 + 4 * (15 * f + i)), e[i]) << "frame " << f << " float " << i;
  }
}

// PC2's sample rate is in the run's frames: with output.every = 3, a sample every 3 frames.
TEST(Cache, Pc2SampleRateIsTheRunsFramesPerSample) {
  const Frames fr = make_frames();
  const std::string dir = scratch_dir("cache_pc2_rate");
  CacheWriter w(dir, {CacheFormat::kPc2}, 20.0, 3);
  for (std::size_t f = 0; f < fr.positions.size(); ++f)
    w.add_frame(double(f) / 20.0, fr.positions[f], fr.triangles[f], {}, fr.colliders[f]);
  w.finish();
  const std::string b = read_bytes(dir + "/cloth.pc2");
  EXPECT_EQ(at<float>(b, 24), 3.0f);
  EXPECT_EQ(at<std::int32_t>(b, 28), 3);
}

TEST(Cache, MddRoundTrips) {
  const Frames fr = make_frames();
  const std::string b = read_bytes(write_all("cache_mdd", fr) + "/cloth.mdd");
  ASSERT_EQ(at<std::int32_t>(b, 0, true), 3);
  ASSERT_EQ(at<std::int32_t>(b, 4, true), 5);
  ASSERT_EQ(b.size(), 8u + 3 * 4 + 3 * 5 * 12);
  EXPECT_FLOAT_EQ(at<float>(b, 8 + 4 * 2, true), 2.0f / 60.0f);
  for (std::size_t f = 0; f < 3; ++f) {
    const std::vector<float> e = fr.expected(f);
    for (std::size_t i = 0; i < e.size(); ++i)
      ASSERT_EQ(at<float>(b, 20 + 4 * (15 * f + i), true), e[i]) << "frame " << f;
  }
}

// The floats in "(x, y, z), ..." of the sample at `frame` of `attribute` in the prim `prim`.
std::vector<float> usd_samples(const std::string& text, const std::string& prim,
                               const std::string& attribute, int frame) {
  const std::size_t p = text.find("def Mesh \"" + prim + "\"");
  const std::size_t a = text.find(attribute + ".timeSamples = {", p);
  const std::size_t s = text.find(fmt::format("\n            {}: [", frame), a);
  if (p == std::string::npos || a == std::string::npos || s == std::string::npos) return {};
  const std::size_t end = text.find(']', s);
  std::string list = text.substr(s, end - s);
  list = list.substr(list.find('[') + 1);
  for (char& c : list)
    if (c == '(' || c == ')' || c == ',') c = ' ';
  std::istringstream in(list);
  std::vector<float> out;
  for (float v; in >> v;) out.push_back(v);
  return out;
}

TEST(Cache, UsdaRoundTrips) {
  const Frames fr = make_frames();
  const std::string text = read_bytes(write_all("cache_usda", fr) + "/cloth.usda");
  EXPECT_EQ(text.rfind("#usda 1.0\n", 0), 0u);
  EXPECT_NE(text.find("endTimeCode = 2\n"), std::string::npos);
  EXPECT_NE(text.find("timeCodesPerSecond = 60\n"), std::string::npos);
  EXPECT_NE(text.find("faceVertexIndices = [0, 2, 1, 4, 2, 3]"), std::string::npos);
  for (int f = 0; f < 3; ++f) {
    EXPECT_EQ(usd_samples(text, "cloth", "points", f), fr.expected(std::size_t(f)));
    EXPECT_EQ(usd_samples(text, "cloth", "normals", f).size(), 15u);
    EXPECT_EQ(usd_samples(text, "collider_0", "points", f)[8], float(f));  // it moves
  }
  EXPECT_EQ(text.find("point3f[] points.timeSamples", text.find("\"ground_0\"")),
            std::string::npos);  // static: one value
  EXPECT_EQ(std::count(text.begin(), text.end(), '{'), std::count(text.begin(), text.end(), '}'));
}

#ifdef DRAPE_HAVE_TINYGLTF
// Position of vertex i at frame f: the base plus the target the animation turns on at f.
TEST(Cache, GlbRoundTripsThroughTinyGltf) {
  const Frames fr = make_frames();
  tinygltf::Model g;
  tinygltf::TinyGLTF loader;
  std::string error, warning;
  ASSERT_TRUE(
      loader.LoadBinaryFromFile(&g, &error, &warning, write_all("cache_glb", fr) + "/cloth.glb"))
      << error;
  ASSERT_EQ(g.meshes.size(), 3u);  // cloth, the moving collider, the ground
  auto floats = [&](int accessor) {
    const tinygltf::Accessor& a = g.accessors[std::size_t(accessor)];
    const tinygltf::BufferView& v = g.bufferViews[std::size_t(a.bufferView)];
    const unsigned char* p = g.buffers[0].data.data() + v.byteOffset + a.byteOffset;
    const std::size_t n = a.count * (a.type == TINYGLTF_TYPE_VEC3 ? 3 : 1);
    std::vector<float> out(n);
    std::memcpy(out.data(), p, 4 * n);
    return out;
  };
  const tinygltf::Primitive& cloth = g.meshes[0].primitives[0];
  ASSERT_EQ(cloth.targets.size(), 3u);
  EXPECT_TRUE(g.meshes[2].primitives[0].targets.empty());  // the ground does not move
  const std::vector<float> base = floats(cloth.attributes.at("POSITION"));
  ASSERT_EQ(g.animations.size(), 1u);
  const tinygltf::AnimationSampler& s = g.animations[0].samplers[0];
  const std::vector<float> times = floats(s.input), weights = floats(s.output);
  ASSERT_EQ(times.size(), 3u);
  EXPECT_FLOAT_EQ(times[2], 2.0f / 60.0f);
  for (std::size_t f = 0; f < 3; ++f) {
    std::vector<float> got = base;
    for (std::size_t k = 0; k < 3; ++k) {
      const std::vector<float> d = floats(cloth.targets[k].at("POSITION"));
      for (std::size_t i = 0; i < got.size(); ++i) got[i] += weights[3 * f + k] * d[i];
    }
    const std::vector<float> e = fr.expected(f);
    for (std::size_t i = 0; i < e.size(); ++i) ASSERT_NEAR(got[i], e[i], 1e-6) << "frame " << f;
  }
}
#endif

TEST(Cache, RunAndExportWriteTheSameCaches) {
  const std::string dir = scratch_dir("cache_run");
  const CliResult r = run_cli(fmt::format(
      "run drape --out {} --quiet --frames 4 --set cloth.grid=[6,6] --format obj,pc2,usda", dir));
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_TRUE(fs::exists(dir + "/frame_0004.obj"));
  const std::string pc2 = read_bytes(dir + "/cloth.pc2");
  ASSERT_EQ(at<std::int32_t>(pc2, 16), 36);
  ASSERT_EQ(at<std::int32_t>(pc2, 28), 5);
  std::vector<Vec3> positions;
  std::vector<std::int32_t> triangles;
  read_obj_frame(dir + "/frame_0004.obj", positions, triangles);
  for (std::size_t i = 0; i < 36; ++i)  // OBJ has 9 digits: float32 within a micrometre
    ASSERT_NEAR(at<float>(pc2, 32 + 4 * (3 * 36 * 4 + 3 * i + 1)), positions[i].y(), 1e-6);
  const std::string usda = read_bytes(dir + "/cloth.usda");
  EXPECT_NE(usda.find("def Mesh \"collider_0\""), std::string::npos);  // the sphere
  EXPECT_NE(usda.find("def Mesh \"ground_0\""), std::string::npos);
  fs::rename(dir + "/cloth.pc2", dir + "/run.pc2");
  const CliResult e = run_cli(fmt::format("export {} --format pc2,mdd", dir));
  ASSERT_EQ(e.code, 0) << e.output;
  EXPECT_EQ(read_bytes(dir + "/cloth.pc2").size(), pc2.size());
  const CliResult again = run_cli(fmt::format("export {} --format mdd", dir));
  EXPECT_EQ(again.code, 3) << again.output;  // refuses to replace without --force
  const CliResult bad = run_cli(fmt::format("export {} --format fbx", dir));
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.output.find("unknown format 'fbx'"), std::string::npos) << bad.output;
}

// A full disk: each cache's .part and the spool lead to /dev/full (through a link, as fopen
// follows it). The message is the disk's ("No space left on device"), both when the 1 MiB
// buffer fills during a write and when only the final flush fails, never an errno left over
// from an earlier call.
TEST(Cache, AFullDiskSaysNoSpaceLeftOnDevice) {
  if (!fs::exists("/dev/full")) GTEST_SKIP() << "no /dev/full";
  const std::string no_space = std::strerror(ENOSPC);
  Frames big;  // 100 000 vertices: 1.2 MB a frame, past the buffer
  std::vector<Vec3> many(100000, Vec3(0.5, 1.0, 0.25));
  big.positions = {many, many};
  big.triangles = {{0, 1, 2}, {0, 1, 2}};
  big.colliders = {{}, {}};
  for (const Frames& fr : {make_frames(), big})
    for (CacheFormat format :
         {CacheFormat::kPc2, CacheFormat::kMdd, CacheFormat::kGlb, CacheFormat::kUsda}) {
      const std::string dir = scratch_dir("cache_full_disk");
      const std::string file = cache_file_name(format);
      fs::create_symlink("/dev/full", fs::path(dir) / (file + ".part"));
      CacheWriter w(dir, {format}, 60.0);
      for (std::size_t f = 0; f < fr.positions.size(); ++f)
        w.add_frame(double(f) / 60.0, fr.positions[f], fr.triangles[f], {}, fr.colliders[f]);
      try {
        w.finish();
        ADD_FAILURE() << file << ": a write to a full disk succeeded";
      } catch (const Error& e) {
        const std::string what = e.what();
        EXPECT_EQ(e.kind(), ErrorKind::kIo);
        EXPECT_NE(what.find(file + ": write failed: " + no_space), std::string::npos) << what;
      }
      EXPECT_FALSE(fs::exists(fs::symlink_status(fs::path(dir) / (file + ".part"))));
    }
  // The spool: its last frames are written when it is closed, before the caches are assembled.
  const Frames fr = make_frames();
  const std::string dir = scratch_dir("cache_full_spool");
  fs::create_symlink("/dev/full", fs::path(dir) / "cloth.spool.part");
  CacheWriter w(dir, {CacheFormat::kPc2}, 60.0);
  for (std::size_t f = 0; f < fr.positions.size(); ++f)
    w.add_frame(double(f) / 60.0, fr.positions[f], fr.triangles[f], {}, fr.colliders[f]);
  try {
    w.finish();
    ADD_FAILURE() << "a spool on a full disk was read back";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("cloth.spool.part: write failed: " + no_space), std::string::npos) << what;
  }
}

// The frames' files of a run folder, and its run.toml, copied to a new folder.
std::string copy_obj_frames(const std::string& from, const std::string& name) {
  const std::string to = scratch_dir(name);
  for (const auto& entry : fs::directory_iterator(from))
    if (entry.path().extension() == ".obj" || entry.path().filename() == "run.toml")
      fs::copy_file(entry.path(), fs::path(to) / entry.path().filename());
  return to;
}

// Float arrays that must agree to float precision; any other word (an index) exactly.
void expect_same_words(const std::string& a, const std::string& b, const std::string& what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  std::size_t differ = 0;
  for (std::size_t at = 0; at + 4 <= a.size(); at += 4) {
    const std::uint32_t x = at_word(a, at), y = at_word(b, at);
    if (x == y) continue;
    const float fx = std::bit_cast<float>(x), fy = std::bit_cast<float>(y);
    const bool numbers = std::isnormal(fx) || std::isnormal(fy);  // not an index's bits
    if (!numbers || std::abs(fx - fy) > 1e-5f) {
      ADD_FAILURE() << what << ": byte " << at << ": " << fx << " vs " << fy;
      if (++differ > 5) return;
    }
  }
}

// The floats of the text after `key` up to the next ']' ("[(x, y), ...]").
std::vector<float> usd_list(const std::string& text, const std::string& key) {
  const std::size_t at = text.find(key);
  if (at == std::string::npos) return {};
  std::string list = text.substr(at + key.size(), text.find(']', at) - at - key.size());
  for (char& c : list)
    if (c == '(' || c == ')' || c == ',' || c == '[') c = ' ';
  std::istringstream in(list);
  std::vector<float> out;
  for (float v; in >> v;) out.push_back(v);
  return out;
}

void expect_near(const std::vector<float>& a, const std::vector<float>& b,
                 const std::string& what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  for (std::size_t i = 0; i < a.size(); ++i)
    ASSERT_NEAR(a[i], b[i], 1e-5) << what << ": value " << i;
}

// A torn run's caches, written again by `drape export` from a copy of its OBJ frames, are the
// run's own: the same vertices (those split by the tear follow the vertex each came from), the
// same topology, the texture coordinates in the glTF and the USD.
TEST(Cache, ExportOfTornObjFramesGivesTheRunsOwnCaches) {
  const std::string run = scratch_dir("cache_torn_run");
  const CliResult r =
      run_cli(fmt::format("run rip --out {} --quiet --frames 60 --set cloth.grid=[22,22] --set "
                          "simulation.solver=xpbd --format obj,pc2,glb,usda",
                          run));
  ASSERT_EQ(r.code, 0) << r.output;
  const std::string copy = copy_obj_frames(run, "cache_torn_export");
  const CliResult e = run_cli(fmt::format("export {} --format pc2,glb,usda", copy));
  ASSERT_EQ(e.code, 0) << e.output;
  std::vector<Vec3> first, later;
  std::vector<std::int32_t> triangles;
  read_obj_frame(run + "/frame_0000.obj", first, triangles);
  read_obj_frame(run + "/frame_0040.obj", later, triangles);
  const std::string pc2 = read_bytes(run + "/cloth.pc2");
  ASSERT_GT(std::size_t(at<std::int32_t>(pc2, 16)), later.size());  // it tears after frame 40
  ASSERT_GT(later.size(), first.size());
  expect_same_words(read_bytes(copy + "/cloth.pc2"), pc2, "cloth.pc2");
  // glTF: the JSON prints bounds in shortest form, so the BIN chunks are compared.
  const std::string glb = read_bytes(run + "/cloth.glb"), again = read_bytes(copy + "/cloth.glb");
  auto bin = [](const std::string& g) { return g.substr(20 + at<std::uint32_t>(g, 12) + 8); };
  EXPECT_NE(again.find("\"TEXCOORD_0\""), std::string::npos);
  expect_same_words(bin(again), bin(glb), "cloth.glb");
  const std::string usda = read_bytes(run + "/cloth.usda"),
                    usda2 = read_bytes(copy + "/cloth.usda");
  const auto indices = [](const std::string& t) {
    const std::size_t at = t.find("faceVertexIndices");
    return t.substr(at, t.find(']', at) - at);
  };
  EXPECT_EQ(indices(usda2), indices(usda));
  const std::vector<float> st = usd_list(usda, "primvars:st = ");
  ASSERT_EQ(st.size(), 2u * std::size_t(at<std::int32_t>(pc2, 16)));
  expect_near(usd_list(usda2, "primvars:st = "), st, "primvars:st");
  for (int f = 0; f <= 60; ++f) {
    expect_near(usd_samples(usda2, "cloth", "points", f), usd_samples(usda, "cloth", "points", f),
                fmt::format("points at frame {}", f));
    expect_near(usd_samples(usda2, "cloth", "normals", f), usd_samples(usda, "cloth", "normals", f),
                fmt::format("normals at frame {}", f));
  }
}

// An export that fails leaves no spool behind, and a frame of another cloth (fewer vertices
// than the frame before) is named, with both counts.
TEST(Cache, AFailedExportNamesTheFrameAndLeavesNoSpool) {
  const std::string dir = scratch_dir("cache_bad_export");
  const std::string other = scratch_dir("cache_bad_export_other");
  ASSERT_EQ(
      run_cli(fmt::format("run drape --out {} --quiet --frames 4 --set cloth.grid=[6,6]", dir))
          .code,
      0);
  ASSERT_EQ(
      run_cli(fmt::format("run drape --out {} --quiet --frames 1 --set cloth.grid=[5,5]", other))
          .code,
      0);
  fs::copy_file(other + "/frame_0000.obj", dir + "/frame_0003.obj",
                fs::copy_options::overwrite_existing);
  const CliResult r = run_cli(fmt::format("export {} --format pc2,usda", dir));
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find(dir + "/frame_0003.obj: 25 vertices, fewer than the 36 of " + dir +
                          "/frame_0002.obj"),
            std::string::npos)
      << r.output;
  EXPECT_FALSE(fs::exists(dir + "/cloth.spool.part"));
  EXPECT_FALSE(fs::exists(dir + "/cloth.pc2"));
  std::ofstream(dir + "/frame_0003.obj") << "v 1 2\n";  // a frame that does not read
  const CliResult bad = run_cli(fmt::format("export {} --format pc2", dir));
  EXPECT_EQ(bad.code, 2) << bad.output;
  EXPECT_NE(bad.output.find("frame_0003.obj:1:"), std::string::npos) << bad.output;
  EXPECT_FALSE(fs::exists(dir + "/cloth.spool.part"));
}

// A killed run leaves its spool; a resumed one cuts it back to the checkpoint and goes on: the
// caches end as an uninterrupted run's.
TEST(Cache, ResumedSpoolGivesTheSameFiles) {
  const Frames fr = make_frames();
  const std::string whole = read_bytes(write_all("cache_whole", fr) + "/cloth.pc2");
  const std::string dir = scratch_dir("cache_resumed");
  {
    CacheWriter killed(dir, {CacheFormat::kPc2}, 60.0);
    for (std::size_t f = 0; f < 3; ++f)  // all three frames spooled, then "killed"
      killed.add_frame(double(f) / 60.0, fr.positions[f], fr.triangles[f], {}, fr.colliders[f]);
  }
  ASSERT_TRUE(fs::exists(dir + "/cloth.spool.part"));
  CacheWriter resumed(dir, {CacheFormat::kPc2}, 60.0);
  ASSERT_TRUE(resumed.resume(0));  // the checkpoint was at frame 0
  EXPECT_EQ(resumed.frames(), 1);
  for (std::size_t f = 1; f < 3; ++f)
    resumed.add_frame(double(f) / 60.0, fr.positions[f], fr.triangles[f], {}, fr.colliders[f]);
  resumed.finish();
  EXPECT_EQ(read_bytes(dir + "/cloth.pc2"), whole);
  CacheWriter none(scratch_dir("cache_no_spool"), {CacheFormat::kPc2}, 60.0);
  EXPECT_FALSE(none.resume(0));
}

TEST(Cache, FormatsKeyIsValidated) {
  EXPECT_THROW(load_scene("drape", {{"output.formats", "[\"obj\", \"obj\"]"}}), Error);
  EXPECT_THROW(load_scene("drape", {{"output.formats", "abc"}}), Error);
  const Settings s = load_scene("drape", {{"output.formats", "pc2,glb"}});
  EXPECT_FALSE(s.output.obj);
  EXPECT_EQ(s.output.caches, (std::vector<std::string>{"pc2", "glb"}));
  EXPECT_TRUE(load_scene("drape").output.obj);
}

}  // namespace
}  // namespace drape::test
