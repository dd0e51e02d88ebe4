// `drape view`: a GLFW window with the shared renderer and Dear ImGui panels. Every change to
// the cloth goes through the library (grab, move, pin, cut, continue_from); the viewer only
// turns mouse and keys into those calls. A script of timed inputs drives the same handlers,
// so a run under Xvfb can be checked. This file holds the window loop and the viewer's
// simulation, camera and pictures; input is in viewer_input.cpp, the panels in
// viewer_panels.cpp.
#include "viewer_state.h"

#include <drape/drape.h>
#include <drape/render.h>

// epoxy first: it provides the OpenGL declarations that GLFW would otherwise take from GL/gl.h.
#include <epoxy/gl.h>
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>
#include <fmt/format.h>
#include <imgui.h>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <numbers>

namespace fs = std::filesystem;

namespace drape::cli {

namespace {

std::string unused_name(const std::string& stem, const std::string& extension) {
  for (int k = 1;; ++k) {
    const std::string name = fmt::format("{}-{:03d}{}", stem, k, extension);
    if (!fs::exists(name)) return name;
  }
}

Image read_window(int width, int height) {
  Image image;
  image.width = width;
  image.height = height;
  std::vector<std::uint8_t> rgba(std::size_t(width) * std::size_t(height) * 4);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadBuffer(GL_BACK);
  glReadPixels(0, 0, width, height, GL_RGBA, GL_UNSIGNED_BYTE, rgba.data());
  image.rgb.resize(std::size_t(width) * std::size_t(height) * 3);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x)
      for (int k = 0; k < 3; ++k)
        image.rgb[(std::size_t(y) * std::size_t(width) + std::size_t(x)) * 3 + std::size_t(k)] =
            rgba[(std::size_t(height - 1 - y) * std::size_t(width) + std::size_t(x)) * 4 +
                 std::size_t(k)];
  return image;
}

}  // namespace

Viewer::Viewer(const ViewOptions& o, GLFWwindow* window)
    : options_(o),
      window_(window),
      base_(load_scene(o.scene, overrides(o.sets))),
      colliders_(base_) {
  edited_ = base_;
  reset_simulation();
  RenderScene scene;
  colliders_.add_to(scene, 0.0);
  set_cloth(scene, *sim_, DrawOptions{});
  int w = 0, h = 0;
  glfwGetFramebufferSize(window_, &w, &h);
  set_orbit(default_camera(base_, scene, double(std::max(w - x0_, 1)) / double(std::max(h, 1))));
  home_ = orbit_;
}

std::vector<Override> Viewer::overrides(const std::vector<std::string>& sets) {
  std::vector<Override> out;
  for (const std::string& s : sets) out.push_back(parse_override(s));
  return out;
}

// Settings changed in the panels: a new simulation that continues from the current state.
void Viewer::rebuild() {
  dirty_ = false;
  try {
    auto next = std::make_unique<Simulation>(edited_);
    if (!next->continue_from(*sim_)) {
      message_ = "the cloth has torn: the new settings apply from the next reset (R)";
      return;
    }
    sim_ = std::move(next);
    failed_ = false;
  } catch (const Error& e) {
    message_ = e.what();
  }
}

void Viewer::advance() {
  move_selection();
  if (failed_) return;
  int frames = 0;
  if (step_once_) {
    frames = 1;
    step_once_ = false;
  } else if (playing_) {
    speed_budget_ += speed_;
    frames = int(speed_budget_);
    speed_budget_ -= frames;
  }
  const auto begin = std::chrono::steady_clock::now();
  try {
    for (int k = 0; k < frames; ++k) sim_->advance_frame();
  } catch (const Error& e) {
    failed_ = true;
    playing_ = false;
    message_ = fmt::format("{}\nPress R to reset.", e.what());
    fmt::print(stderr, "drape view: {}\n", e.what());
  }
  if (frames > 0)
    step_ms_ = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - begin)
                   .count() /
               frames;
  const auto now = std::chrono::steady_clock::now();
  if (frames > 0 && now - last_stats_ > std::chrono::milliseconds(250)) {
    last_stats_ = now;
    stats_ = sim_->stats();
    for (auto [series, value] : {std::pair{&kinetic_, stats_.kinetic},
                                 {&elastic_, stats_.elastic},
                                 {&total_, stats_.total}}) {
      series->push_back(float(value));
      if (series->size() > 240) series->erase(series->begin());
    }
  }
}

void Viewer::draw_scene(Renderer& renderer, int width, int height) {
  RenderScene scene;
  colliders_.add_to(scene, sim_->state().time);  // the panels never change the colliders
  set_cloth(scene, *sim_, draw_);
  if (drag_ == Drag::kGrab) {  // the grab spring, from the particle to the cursor
    const Vec3 p = position(grab_particle_);
    Vec3 target = grab_plane_point_;
    const RenderCamera cam = camera();
    const Vec3 n = (cam.target - cam.eye).normalized(), d = ray(cursor_x_, cursor_y_);
    if (std::abs(d.dot(n)) > 1e-9)
      target = cam.eye + (grab_plane_point_ - cam.eye).dot(n) / d.dot(n) * d;
    for (const Vec3& q : {p, target}) {
      for (int k = 0; k < 3; ++k) {
        scene.lines.push_back(float(q[k]));
        scene.line_colors.push_back(k == 0 ? 1.0f : 0.8f);
      }
    }
  }
  renderer.draw(scene, camera(), sim_->settings().render, draw_, std::max(width - x0_, 1), height,
                x0_);
}

// After the frame is drawn, before it is shown.
void Viewer::capture(int width, int height) {
  if (screenshot_requested_) {
    screenshot_requested_ = false;
    const std::string name = unused_name("drape-screenshot", ".png");
    write_png_rgb(name, read_window(width, height));
    message_ = fmt::format("screenshot: {}", name);
    fmt::print("drape view: screenshot {}\n", name);
  }
  if (recording_) {
    write_png_rgb((fs::path(record_dir_) / picture_file_name(recorded_++)).string(),
                  read_window(width, height));
  }
}

void Viewer::summary(int frames) const {
  fmt::print(
      "drape view: {} frames shown, t = {:.3f} s; {} grab{}, {} edge{} cut, {} pin{} changed\n",
      frames, sim_->state().time, grabs_, grabs_ == 1 ? "" : "s", edges_cut_,
      edges_cut_ == 1 ? "" : "s", pins_changed_, pins_changed_ == 1 ? "" : "s");
}

int Viewer::width() const {
  int w = 0, h = 0;
  glfwGetFramebufferSize(window_, &w, &h);
  return std::max(w, 1);
}

int Viewer::height() const {
  int w = 0, h = 0;
  glfwGetFramebufferSize(window_, &w, &h);
  return std::max(h, 1);
}

void Viewer::set_orbit(const RenderCamera& c) {
  orbit_.up = c.up.normalized();
  orbit_.target = c.target;
  orbit_.fov = c.fov;
  const Vec3 d = c.eye - c.target;
  orbit_.distance = d.norm();
  Vec3 front = Vec3::UnitZ() - Vec3::UnitZ().dot(orbit_.up) * orbit_.up;
  if (front.norm() < 0.3) front = Vec3::UnitX() - Vec3::UnitX().dot(orbit_.up) * orbit_.up;
  orbit_.front = front.normalized();
  const Vec3 side = orbit_.up.cross(orbit_.front);
  const Vec3 u = d.normalized();
  orbit_.pitch = std::asin(std::clamp(u.dot(orbit_.up), -1.0, 1.0));
  orbit_.yaw = std::atan2(u.dot(side), u.dot(orbit_.front));
}

RenderCamera Viewer::camera() const {
  RenderCamera c;
  const Vec3 side = orbit_.up.cross(orbit_.front);
  const Vec3 dir =
      std::cos(orbit_.pitch) * (std::cos(orbit_.yaw) * orbit_.front + std::sin(orbit_.yaw) * side) +
      std::sin(orbit_.pitch) * orbit_.up;
  c.target = orbit_.target;
  c.eye = orbit_.target + orbit_.distance * dir;
  c.up = orbit_.up;
  c.fov = orbit_.fov;
  return c;
}

Vec3 Viewer::ray(double x, double y) const {
  return pixel_ray(camera(), view_width(), height(), x - x0_, y);
}

Vec3 Viewer::position(std::int32_t p) const {
  const State& s = sim_->state();
  return Vec3(s.x[std::size_t(p)], s.y[std::size_t(p)], s.z[std::size_t(p)]);
}

void Viewer::fit_view() {
  RenderScene scene;
  set_cloth(scene, *sim_, DrawOptions{});
  const double radius = std::max(0.5 * (scene.hi - scene.lo).norm(), 0.05);
  orbit_.target = 0.5 * (scene.lo + scene.hi);
  const double half = 0.5 * orbit_.fov * std::numbers::pi / 180.0;
  const double aspect = double(view_width()) / double(height());
  orbit_.distance = 1.15 * radius / std::sin(std::atan(std::min(1.0, aspect) * std::tan(half)));
}

void Viewer::reset_simulation() {
  try {
    auto next = std::make_unique<Simulation>(edited_);
    sim_ = std::move(next);
  } catch (const Error& e) {  // edited settings the model refuses: back to the scene's
    message_ = e.what();
    edited_ = base_;
    sim_ = std::make_unique<Simulation>(edited_);
  }
  failed_ = false;
  drag_ = Drag::kNone;
  last_grabbed_ = -1;
  // Cuts follow the cursor over the cloth in steps of at most a few cells.
  std::vector<double> rest(sim_->model().springs.rest);
  std::nth_element(rest.begin(), rest.begin() + std::ptrdiff_t(rest.size() / 2), rest.end());
  max_cut_jump_ = rest.empty() ? 0.05 : 4.0 * rest[rest.size() / 2];
  stats_ = sim_->stats();
  kinetic_.clear(), elastic_.clear(), total_.clear();
}

std::vector<std::int32_t> Viewer::selected() const {
  static const char* corners[] = {"corner:top-left", "corner:top-right", "corner:bottom-left",
                                  "corner:bottom-right"};
  if (selection_ == 0) return sim_->kinematics().pinned;
  if (selection_ == 5)
    return last_grabbed_ >= 0 ? std::vector<std::int32_t>{last_grabbed_}
                              : std::vector<std::int32_t>{};
  if (!sim_->model().grid_nu) return {};
  try {
    return select_particles(sim_->model(), corners[selection_ - 1], "viewer");
  } catch (const Error&) {
    return {};
  }
}

void Viewer::toggle_recording() {
  if (recording_) {
    recording_ = false;
    message_ = fmt::format("recorded {} frames in {}/", recorded_, record_dir_);
    fmt::print("drape view: {}\n", message_);
    return;
  }
  record_dir_ = unused_name("drape-recording", "");
  fs::create_directories(record_dir_);
  recorded_ = 0;
  recording_ = true;
}

namespace {

void on_glfw_error(int code, const char* text) {
  fmt::print(stderr, "drape view: GLFW error {:#x}: {}\n", code, text);
}

// GLFW from glfwInit to glfwTerminate, which also closes the window when view() throws.
struct Glfw {
  Glfw() {
    glfwSetErrorCallback(on_glfw_error);
    if (!glfwInit())
      throw Error(ErrorKind::kIo,
                  fmt::format("drape view needs a display{}; on a machine without one run it "
                              "under xvfb-run, or make pictures with `drape run --render` or "
                              "`drape render`",
                              std::getenv("DISPLAY") ? "" : " (DISPLAY is not set)"));
  }
  ~Glfw() { glfwTerminate(); }
  Glfw(const Glfw&) = delete;
  Glfw& operator=(const Glfw&) = delete;
};

// A window with an OpenGL 3.3 core context, current on this thread. A scripted run (--frames)
// does not wait for the display's refresh.
GLFWwindow* open_window(const ViewOptions& o) {
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
  glfwWindowHint(GLFW_SAMPLES, 4);
  GLFWwindow* window = glfwCreateWindow(
      o.width, o.height, fmt::format("drape: {}", o.scene).c_str(), nullptr, nullptr);
  if (!window)
    throw Error(ErrorKind::kIo, "drape view: no OpenGL 3.3 core window could be created");
  glfwMakeContextCurrent(window);
  glfwSwapInterval(o.frames > 0 ? 0 : 1);
  return window;
}

// Dear ImGui on the window. It installs no GLFW callbacks of its own: the viewer's pass the
// events on to it first (viewer_input.cpp).
struct ImGuiSession {
  explicit ImGuiSession(GLFWwindow* window) {
    IMGUI_CHECKVERSION();
    ImGui::CreateContext();
    ImGui::GetIO().IniFilename = nullptr;  // no imgui.ini left in the user's folder
    ImGui::StyleColorsDark();
    ImGui_ImplGlfw_InitForOpenGL(window, false);
    ImGui_ImplOpenGL3_Init("#version 330 core");
  }
  ~ImGuiSession() {
    ImGui_ImplOpenGL3_Shutdown();
    ImGui_ImplGlfw_Shutdown();
    ImGui::DestroyContext();
  }
  ImGuiSession(const ImGuiSession&) = delete;
  ImGuiSession& operator=(const ImGuiSession&) = delete;
};

// The 3D view, the panels over it, and the pictures taken of both: the screenshot of --frames
// at the last frame.
void draw_frame(const ViewOptions& o, Viewer& viewer, Renderer& renderer, int frame, int w, int h) {
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  viewer.draw_scene(renderer, w, h);
  ImGui_ImplOpenGL3_NewFrame();
  ImGui_ImplGlfw_NewFrame();
  ImGui::NewFrame();
  viewer.panels();
  ImGui::Render();
  ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
  viewer.capture(w, h);
  const bool last = o.frames > 0 && frame + 1 >= o.frames;
  if (last && !o.screenshot.empty()) {
    write_png_rgb(o.screenshot, read_window(w, h));
    fmt::print("drape view: screenshot {}\n", o.screenshot);
  }
}

// Shows frames until the window is closed or --frames have been shown; returns how many.
int window_loop(const ViewOptions& o, GLFWwindow* window, Viewer& viewer) {
  Renderer renderer;
  int frame = 0;
  while (!glfwWindowShouldClose(window)) {
    glfwPollEvents();
    viewer.play_script(frame);
    if (viewer.wants_rebuild()) viewer.rebuild();
    viewer.advance();
    int w = 0, h = 0;
    glfwGetFramebufferSize(window, &w, &h);
    if (w > 0 && h > 0) draw_frame(o, viewer, renderer, frame, w, h);  // not while minimised
    glfwSwapBuffers(window);
    ++frame;
    if (o.frames > 0 && frame >= o.frames) break;
  }
  return frame;
}

}  // namespace

int view(const ViewOptions& o) {
  std::vector<ScriptEvent> script;
  if (!o.script.empty()) script = read_script(o.script);
  // The scene is read before any window opens, so that a bad scene fails the same way as in
  // `drape run`.
  (void)load_scene(o.scene, Viewer::overrides(o.sets));
  const Glfw glfw;
  GLFWwindow* window = open_window(o);
  const ImGuiSession imgui(window);
  Viewer viewer(o, window);
  viewer.set_script(std::move(script));
  install_input_callbacks(window, &viewer);
  const int frames = window_loop(o, window, viewer);
  glfwSetWindowUserPointer(window, nullptr);
  viewer.summary(frames);
  glfwDestroyWindow(window);
  return 0;
}

}  // namespace drape::cli
