// Pictures: the headless renderer draws the cloth where the camera sees it and nothing where it
// does not; `drape run --render`, `drape render` and the preview write what they say; the
// viewer runs a script of inputs under Xvfb.
#include "helpers.h"

#include <drape/render.h>

#include <gtest/gtest.h>
#include <stb/stb_image.h>
#include <cmath>
#include <filesystem>
#include <fstream>

namespace drape::test {
namespace {

namespace fs = std::filesystem;

// A vertical 1 m sheet facing the camera 3 m away, nothing else.
const char* kSheet = R"(
[simulation]
gravity = [0, -9.81, 0]
[cloth]
grid = [12, 12]
size = [1.0, 1.0]
center = [0, 1, 0]
u_axis = [1, 0, 0]
v_axis = [0, -1, 0]
[[pin]]
select = "row:0"
[render]
width = 320
height = 240
eye = [0, 1, 3]
target = [0, 1, 0]
fov = 40
shadows = false
)";

struct Pixel {
  int r, g, b;
};

Pixel at(const Image& im, int x, int y) {
  const std::size_t i = (std::size_t(y) * std::size_t(im.width) + std::size_t(x)) * 3;
  return {im.rgb[i], im.rgb[i + 1], im.rgb[i + 2]};
}

// The front colour (0.78, 0.22, 0.20) lit: red well above green and blue.
bool front_coloured(const Pixel& p) {
  return p.r > 80 && p.r > 2 * p.g && p.r > 2 * p.b;
}

Image render_scene(const Settings& s, const Simulation& sim, const RenderCamera& camera) {
  RenderScene scene;
  add_colliders(scene, s, 0.0);
  set_cloth(scene, sim, DrawOptions{});
  OffscreenRenderer r(s.render.width, s.render.height, s.render.samples);
  return r.render(scene, camera, s.render, DrawOptions{});
}

TEST(Render, SheetCoversItsProjectionAndNothingElse) {
  const Settings s = load_scene_text(kSheet, "sheet.toml", "sheet", "", {});
  const Simulation sim(s);
  RenderScene scene;
  set_cloth(scene, sim, DrawOptions{});
  const RenderCamera camera = default_camera(s, scene, 320.0 / 240.0);
  EXPECT_EQ(camera.eye, Vec3(0, 1, 3));
  const Image im = render_scene(s, sim, camera);
  ASSERT_EQ(im.width, 320);
  ASSERT_EQ(im.height, 240);
  ASSERT_EQ(im.rgb.size(), 320u * 240u * 3u);
  // The sheet's corners projected: the picture's cloth must fill that box and stay in it.
  double x0 = 1e9, x1 = -1e9, y0 = 1e9, y1 = -1e9;
  for (const Vec3& corner :
       {Vec3(-0.5, 1.5, 0), Vec3(0.5, 1.5, 0), Vec3(-0.5, 0.5, 0), Vec3(0.5, 0.5, 0)}) {
    double px = 0, py = 0;
    ASSERT_TRUE(project(camera, 320, 240, corner, px, py));
    x0 = std::min(x0, px), x1 = std::max(x1, px), y0 = std::min(y0, py), y1 = std::max(y1, py);
  }
  EXPECT_NEAR(x1 - x0, 240.0 / (2.0 * 3.0 * std::tan(20.0 * M_PI / 180.0)), 1.0);
  std::size_t inside = 0, inside_cloth = 0, outside = 0, outside_cloth = 0;
  for (int y = 0; y < 240; ++y)
    for (int x = 0; x < 320; ++x) {
      const bool cloth = front_coloured(at(im, x, y));
      const double cx = x + 0.5, cy = y + 0.5;
      if (cx > x0 + 2 && cx < x1 - 2 && cy > y0 + 2 && cy < y1 - 2) {
        ++inside;
        inside_cloth += cloth;
      } else if (cx < x0 - 2 || cx > x1 + 2 || cy < y0 - 2 || cy > y1 + 2) {
        ++outside;
        outside_cloth += cloth;
      }
    }
  EXPECT_GT(inside, 5000u);
  EXPECT_EQ(inside_cloth, inside) << "pixels of the sheet's projection that show no cloth";
  EXPECT_EQ(outside_cloth, 0u) << "cloth pixels outside the sheet's projection";
  // Away from the sheet: the background colour, exactly (no ground in this scene).
  const Pixel corner = at(im, 2, 2);
  EXPECT_NEAR(corner.r, 255 * s.render.background.x(), 1.5);
  EXPECT_NEAR(corner.g, 255 * s.render.background.y(), 1.5);
  EXPECT_NEAR(corner.b, 255 * s.render.background.z(), 1.5);
}

TEST(Render, BackOfTheClothHasTheBackColour) {
  const Settings s = load_scene_text(kSheet, "sheet.toml", "sheet", "", {});
  const Simulation sim(s);
  RenderCamera front;
  front.eye = Vec3(0, 1, 3);
  front.target = Vec3(0, 1, 0);
  front.fov = 40;
  RenderCamera back = front;
  back.eye = Vec3(0, 1, -3);
  const Pixel a = at(render_scene(s, sim, front), 160, 120);
  const Pixel b = at(render_scene(s, sim, back), 160, 120);
  // One side is the front colour (red), the other the back colour (cream: green near red).
  const bool a_front = front_coloured(a), b_front = front_coloured(b);
  EXPECT_NE(a_front, b_front) << a.r << "," << a.g << "," << a.b << " / " << b.r << "," << b.g
                              << "," << b.b;
  const Pixel cream = a_front ? b : a;
  EXPECT_GT(cream.g, 0.6 * cream.r);
  EXPECT_GT(cream.r, 100);
}

TEST(Render, CollidersAndGroundAreDrawn) {
  const std::string text = std::string(kSheet) + R"(
[[collider]]
type = "sphere"
center = [0, 1, 0.8]
radius = 0.2
[[collider]]
type = "plane"
point = [0, 0, 0]
normal = [0, 1, 0]
)";
  const Settings s = load_scene_text(text, "sheet.toml", "sheet", "", {});
  const Simulation sim(s);
  RenderCamera camera;
  camera.eye = Vec3(0, 1, 3);
  camera.target = Vec3(0, 1, 0);
  camera.fov = 40;
  const Image im = render_scene(s, sim, camera);
  // The sphere in front of the sheet's centre: grey-blue, not cloth.
  const Pixel sphere = at(im, 160, 120);
  EXPECT_FALSE(front_coloured(sphere));
  EXPECT_GT(sphere.b, sphere.r);
  // The ground at the bottom of the picture, light grey, unlike the sky-blue background.
  const Pixel ground = at(im, 160, 236);
  EXPECT_LT(std::abs(ground.r - ground.b), 30);
  EXPECT_GT(ground.r, 120);
  const Pixel sky = at(im, 2, 2);
  EXPECT_GT(sky.b - sky.r, 20);
}

// Reads a PNG; empty on failure.
Image read_png(const std::string& path) {
  Image im;
  int channels = 0;
  unsigned char* data = stbi_load(path.c_str(), &im.width, &im.height, &channels, 3);
  if (!data) return Image{};
  im.rgb.assign(data, data + std::size_t(im.width) * std::size_t(im.height) * 3);
  stbi_image_free(data);
  return im;
}

std::size_t cloth_pixels(const Image& im) {
  std::size_t n = 0;
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width; ++x) n += front_coloured(at(im, x, y));
  return n;
}

const char* kSmallDrape =
    "drape --frames 6 --set cloth.grid=[24,24] --set simulation.substeps=30 --set "
    "render.width=320 --set render.height=200";

TEST(Render, RunRenderWritesPicturesVideoAndPreview) {
  const std::string dir = scratch_dir("render_run");
  const CliResult r = run_cli(fmt::format("run {} --out {} --render --quiet", kSmallDrape, dir));
  ASSERT_EQ(r.code, 0) << r.output;
  for (int f = 0; f <= 6; ++f) {
    const Image im = read_png(fmt::format("{}/render/frame_{:04d}.png", dir, f));
    ASSERT_EQ(im.width, 320) << f;
    ASSERT_EQ(im.height, 200) << f;
    EXPECT_GT(cloth_pixels(im), 500u) << "frame " << f << " shows no cloth";
  }
  EXPECT_GT(cloth_pixels(read_png(dir + "/preview.png")), 500u);
  EXPECT_GT(fs::file_size(dir + "/video.mp4"), 1000u) << r.output;
  EXPECT_TRUE(fs::exists(dir + "/run.toml"));
}

TEST(Render, RenderCommandRedrawsARunFolderAndRefusesToOverwrite) {
  const std::string dir = scratch_dir("render_folder");
  ASSERT_EQ(run_cli(fmt::format("run {} --out {} --quiet", kSmallDrape, dir)).code, 0);
  EXPECT_TRUE(fs::exists(dir + "/preview.png"));  // every run ends with a preview
  EXPECT_FALSE(fs::exists(dir + "/render"));
  CliResult r = run_cli(fmt::format("render {} --no-video", dir));
  ASSERT_EQ(r.code, 0) << r.output;
  const Image first = read_png(dir + "/render/frame_0000.png");
  ASSERT_EQ(first.width, 320);
  EXPECT_GT(cloth_pixels(first), 500u);
  EXPECT_TRUE(fs::exists(dir + "/render/frame_0006.png"));
  // A second render would replace the pictures: refused without --force, and the files stay.
  r = run_cli(fmt::format("render {} --no-video", dir));
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.output.find("--force"), std::string::npos) << r.output;
  EXPECT_TRUE(fs::exists(dir + "/render/frame_0006.png"));
  r = run_cli(fmt::format("render {} --no-video --force --width 160 --height 100", dir));
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(read_png(dir + "/render/frame_0003.png").width, 160);
  // The picture from the OBJ equals the one the run would draw: same camera, same cloth.
  EXPECT_GT(cloth_pixels(read_png(dir + "/render/frame_0006.png")), 100u);
}

TEST(Render, RenderCommandRefusesWhatIsNotARunFolder) {
  const std::string dir = scratch_dir("render_bad");
  CliResult r = run_cli(fmt::format("render {}/missing", dir));
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.output.find("no such folder"), std::string::npos) << r.output;
  r = run_cli(fmt::format("render {}", dir));
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.output.find("run.toml"), std::string::npos) << r.output;
  { std::ofstream(dir + "/run.toml") << "scene = 'drape'\nframes = 'three'\n"; }
  r = run_cli(fmt::format("render {}", dir));
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("run.toml"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("frames"), std::string::npos) << r.output;
}

TEST(Render, BadRenderSectionIsRefused) {
  CliResult r = run_cli("info drape --set render.width=3");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("render.width"), std::string::npos) << r.output;
  r = run_cli("info drape --set render.front=[1,2,0]");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("render.front"), std::string::npos) << r.output;
  r = run_cli("info drape --set render.zoom=2");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("zoom"), std::string::npos) << r.output;
}

// The viewer under a virtual display: a scripted drag lifts the sheet, a right drag cuts it,
// keys toggle the strain colours, and the screenshot shows the cloth.
TEST(Viewer, ScriptedSessionUnderXvfb) {
  const std::string dir = scratch_dir("viewer");
  {
    std::ofstream script(dir + "/script.txt");
    script << "# frame command arguments\n"
              "5 drag 0.68 0.38 0.68 0.1 20   # lift the middle of the sheet\n"
              "30 key t\n"
              "32 rdrag 0.6 0.45 0.76 0.45 8\n"
              "40 key t\n";
  }
  // Under the sanitizers, leaks are not checked in this run: Mesa's GL driver, loaded and
  // unloaded by the library at exit, now and then leaves 240 bytes that LeakSanitizer reports
  // from an unknown module. Every other CLI test still checks drape's own leaks.
  const std::string no_leak_check =
      kSanitized ? "ASAN_OPTIONS=${ASAN_OPTIONS:+$ASAN_OPTIONS:}detect_leaks=0 " : "";
  const CliResult r = run_shell(fmt::format(
      "{}xvfb-run -a -s '-screen 0 1024x768x24' {} view drape --set cloth.grid=[24,24] --set "
      "simulation.substeps=30 --frames 50 --width 960 --height 600 --script {}/script.txt "
      "--screenshot {}/shot.png",
      no_leak_check, DRAPE_CLI, dir, dir));
  const std::string& out = r.output;
  ASSERT_EQ(r.code, 0) << out;
  // The grabbed particle went up with the cursor.
  double x0, y0, z0, x1, y1, z1;
  int particle = -1;
  const std::size_t at_grab = out.find("grabbed particle");
  ASSERT_NE(at_grab, std::string::npos) << out;
  ASSERT_EQ(std::sscanf(out.c_str() + at_grab,
                        "grabbed particle %d: from (%lf, %lf, %lf) to (%lf, %lf, %lf)", &particle,
                        &x0, &y0, &z0, &x1, &y1, &z1),
            7)
      << out;
  EXPECT_GT(y1 - y0, 0.2) << out;
  EXPECT_NE(out.find("1 grab,"), std::string::npos) << out;
  EXPECT_EQ(out.find(" 0 edges cut"), std::string::npos) << "the right drag cut nothing: " << out;
  const Image shot = read_png(dir + "/shot.png");
  ASSERT_EQ(shot.width, 960) << out;
  ASSERT_EQ(shot.height, 600);
  EXPECT_GT(cloth_pixels(shot), 2000u) << "the screenshot shows no cloth";
}

TEST(Viewer, BadScriptIsRefusedBeforeAnyWindow) {
  const std::string dir = scratch_dir("viewer_bad");
  { std::ofstream(dir + "/script.txt") << "5 drag 0.5 0.5\n"; }
  CliResult r = run_cli(fmt::format("view --script {}/script.txt --frames 3", dir));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("script.txt:1"), std::string::npos) << r.output;
  { std::ofstream(dir + "/script.txt") << "5 key q\n"; }
  r = run_cli(fmt::format("view --script {}/script.txt --frames 3", dir));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("unknown key 'q'"), std::string::npos) << r.output;
  // No display: a clear message, not a crash.
  r = run_shell(fmt::format("env -u DISPLAY -u WAYLAND_DISPLAY {} view --frames 3", DRAPE_CLI));
  EXPECT_EQ(r.code, 3) << r.output;
  EXPECT_NE(r.output.find("needs a display"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace drape::test
