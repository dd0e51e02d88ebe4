// `drape view`: a GLFW window with the shared renderer and Dear ImGui panels. Every change to
// the cloth goes through the library (grab, move, pin, cut, continue_from); the viewer only
// turns mouse and keys into those calls. A script of timed inputs drives the same handlers,
// so a run under Xvfb can be checked.
#include "viewer.h"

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
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <set>
#include <sstream>

namespace fs = std::filesystem;

namespace drape::cli {

namespace {

// One timed input of a --script file.
struct ScriptEvent {
  int frame = 0;
  std::string command;                    // drag, rdrag, key, hold
  double x0 = 0, y0 = 0, x1 = 0, y1 = 0;  // window fractions
  int frames = 1;                         // drag and hold length
  std::string key;
};

const std::map<std::string, int>& key_names() {
  static const std::map<std::string, int> names = {{"space", GLFW_KEY_SPACE},
                                                   {"n", GLFW_KEY_N},
                                                   {"r", GLFW_KEY_R},
                                                   {"f", GLFW_KEY_F},
                                                   {"home", GLFW_KEY_HOME},
                                                   {"w", GLFW_KEY_W},
                                                   {"s", GLFW_KEY_S},
                                                   {"p", GLFW_KEY_P},
                                                   {"t", GLFW_KEY_T},
                                                   {"x", GLFW_KEY_X},
                                                   {"tab", GLFW_KEY_TAB},
                                                   {"up", GLFW_KEY_UP},
                                                   {"down", GLFW_KEY_DOWN},
                                                   {"left", GLFW_KEY_LEFT},
                                                   {"right", GLFW_KEY_RIGHT},
                                                   {"pageup", GLFW_KEY_PAGE_UP},
                                                   {"pagedown", GLFW_KEY_PAGE_DOWN},
                                                   {"c", GLFW_KEY_C},
                                                   {"v", GLFW_KEY_V},
                                                   {"h", GLFW_KEY_H},
                                                   {"escape", GLFW_KEY_ESCAPE}};
  return names;
}

std::vector<ScriptEvent> read_script(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw Error(ErrorKind::kIo, fmt::format("{}: cannot read the script", path));
  std::vector<ScriptEvent> events;
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    if (const auto hash = line.find('#'); hash != std::string::npos) line.resize(hash);
    std::istringstream words(line);
    ScriptEvent e;
    if (!(words >> e.frame)) {
      if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
      throw Error(ErrorKind::kInput, fmt::format("{}:{}: a line starts with the frame number "
                                                 "at which it happens",
                                                 path, number));
    }
    const auto fail = [&](const std::string& what) {
      throw Error(ErrorKind::kInput, fmt::format("{}:{}: {}", path, number, what));
    };
    if (e.frame < 0) fail("the frame must be 0 or more");
    if (!(words >> e.command)) fail("a command must follow the frame: drag, rdrag, key or hold");
    if (e.command == "drag" || e.command == "rdrag") {
      if (!(words >> e.x0 >> e.y0 >> e.x1 >> e.y1 >> e.frames))
        fail(
            fmt::format("{} X0 Y0 X1 Y1 FRAMES (positions as fractions of the window)", e.command));
      for (double v : {e.x0, e.y0, e.x1, e.y1})
        if (!(v >= 0.0 && v <= 1.0)) fail("positions are fractions of the window, in [0, 1]");
    } else if (e.command == "key" || e.command == "hold") {
      if (!(words >> e.key)) fail(fmt::format("{} needs a key name", e.command));
      if (!key_names().contains(e.key)) {
        std::string all;
        for (const auto& [name, code] : key_names()) all += (all.empty() ? "" : ", ") + name;
        fail(fmt::format("unknown key '{}'; keys: {}", e.key, all));
      }
      if (e.command == "hold" && !(words >> e.frames)) fail("hold KEY FRAMES");
    } else {
      fail(fmt::format("unknown command '{}'; commands: drag, rdrag, key, hold", e.command));
    }
    if (e.frames < 1) fail("FRAMES must be 1 or more");
    std::string extra;
    if (words >> extra) fail(fmt::format("unexpected '{}' at the end of the line", extra));
    events.push_back(e);
  }
  return events;
}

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

class Viewer {
 public:
  Viewer(const ViewOptions& o, GLFWwindow* window)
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

  static std::vector<Override> overrides(const std::vector<std::string>& sets) {
    std::vector<Override> out;
    for (const std::string& s : sets) out.push_back(parse_override(s));
    return out;
  }

  // --- input ---------------------------------------------------------------------------
  void mouse_button(int button, bool pressed, double x, double y) {
    cursor_x_ = x, cursor_y_ = y;
    if (button == GLFW_MOUSE_BUTTON_LEFT && pressed) {
      const bool pan = glfwGetKey(window_, GLFW_KEY_LEFT_SHIFT) == GLFW_PRESS;
      Vec3 hit;
      const std::int32_t p = pan ? -1 : sim_->pick(camera().eye, ray(x, y), &hit);
      if (p >= 0) {
        drag_ = Drag::kGrab;
        grab_particle_ = p;
        grab_plane_point_ = hit;
        grab_start_ = position(p);
        last_grabbed_ = p;
        sim_->grab(p, hit);
        ++grabs_;
      } else {
        drag_ = pan ? Drag::kPan : Drag::kOrbit;
      }
    } else if (button == GLFW_MOUSE_BUTTON_MIDDLE && pressed) {
      drag_ = Drag::kPan;
    } else if (button == GLFW_MOUSE_BUTTON_RIGHT && pressed) {
      Vec3 hit;
      cut_has_point_ = sim_->pick(camera().eye, ray(x, y), &hit) >= 0;
      cut_point_ = hit;
      drag_ = Drag::kCut;
    } else if (!pressed) {
      if (drag_ == Drag::kGrab) {
        const Vec3 now = position(grab_particle_);
        fmt::print(
            "drape view: grabbed particle {}: from ({:.3f}, {:.3f}, {:.3f}) to ({:.3f}, "
            "{:.3f}, {:.3f})\n",
            grab_particle_, grab_start_.x(), grab_start_.y(), grab_start_.z(), now.x(), now.y(),
            now.z());
        sim_->release();
      }
      drag_ = Drag::kNone;
    }
    last_x_ = x, last_y_ = y;
  }

  void cursor(double x, double y) {
    cursor_x_ = x, cursor_y_ = y;
    const double dx = x - last_x_, dy = y - last_y_;
    last_x_ = x, last_y_ = y;
    switch (drag_) {
      case Drag::kNone:
        return;
      case Drag::kGrab: {
        // The cursor's ray meets the plane through the grab point that faces the camera.
        const RenderCamera cam = camera();
        const Vec3 n = (cam.target - cam.eye).normalized(), d = ray(x, y);
        const double denom = d.dot(n);
        if (std::abs(denom) < 1e-9) return;
        const double s = (grab_plane_point_ - cam.eye).dot(n) / denom;
        if (s > 0.0) sim_->grab(grab_particle_, cam.eye + s * d);
        return;
      }
      case Drag::kOrbit:
        orbit_.yaw -= 0.008 * dx;
        orbit_.pitch = std::clamp(orbit_.pitch + 0.008 * dy, -1.5, 1.5);
        return;
      case Drag::kPan: {
        const RenderCamera cam = camera();
        const Vec3 forward = (cam.target - cam.eye).normalized();
        const Vec3 right = forward.cross(cam.up).normalized(), up = right.cross(forward);
        const double scale =
            2.0 * orbit_.distance * std::tan(0.5 * cam.fov * std::numbers::pi / 180.0) / height();
        orbit_.target += scale * (-dx * right + dy * up);
        return;
      }
      case Drag::kCut: {
        Vec3 hit;
        if (sim_->pick(camera().eye, ray(x, y), &hit) < 0) {
          cut_has_point_ = false;
          return;
        }
        // A jump (the cursor crossed onto another layer or piece) starts a new cut.
        const double jump = (hit - cut_point_).norm();
        if (cut_has_point_ && jump > 0.0 && jump < max_cut_jump_)
          edges_cut_ += sim_->cut(cut_point_, hit);
        cut_point_ = hit;
        cut_has_point_ = true;
        return;
      }
    }
  }

  void scroll(double dy) { orbit_.distance *= std::pow(0.9, dy); }

  void key(int key, bool pressed) {
    if (!pressed) {
      held_.erase(key);
      return;
    }
    held_.insert(key);
    switch (key) {
      case GLFW_KEY_SPACE:
        playing_ = !playing_;
        break;
      case GLFW_KEY_N:
        playing_ = false;
        step_once_ = true;
        break;
      case GLFW_KEY_R:
        reset_simulation();
        break;
      case GLFW_KEY_F:
        fit_view();
        break;
      case GLFW_KEY_HOME:
        orbit_ = home_;
        break;
      case GLFW_KEY_W:
        draw_.wireframe = !draw_.wireframe;
        break;
      case GLFW_KEY_S:
        draw_.springs = !draw_.springs;
        break;
      case GLFW_KEY_P:
        draw_.pinned = !draw_.pinned;
        break;
      case GLFW_KEY_T:
        draw_.strain = !draw_.strain;
        break;
      case GLFW_KEY_X: {  // pin or unpin the particle under the cursor
        const std::int32_t p = sim_->pick(camera().eye, ray(cursor_x_, cursor_y_));
        if (p >= 0) {
          sim_->set_pinned(p, !sim_->is_pinned(p));
          ++pins_changed_;
          message_ = fmt::format("particle {} {}", p, sim_->is_pinned(p) ? "pinned" : "freed");
        }
        break;
      }
      case GLFW_KEY_TAB:
        selection_ = (selection_ + 1) % int(selection_names().size());
        break;
      case GLFW_KEY_C:
        screenshot_requested_ = true;
        break;
      case GLFW_KEY_V:
        toggle_recording();
        break;
      case GLFW_KEY_H:
      case GLFW_KEY_F1:
        show_help_ = !show_help_;
        break;
      case GLFW_KEY_ESCAPE:
        glfwSetWindowShouldClose(window_, GLFW_TRUE);
        break;
      default:
        break;
    }
  }

  // --- the frame --------------------------------------------------------------------------
  void play_script(int frame) {
    for (const ScriptEvent& e : script_) {
      const int end = e.frame + e.frames;
      if (frame < e.frame || frame > end) continue;
      if (e.command == "key" && frame == e.frame) {
        key(key_names().at(e.key), true);
        key(key_names().at(e.key), false);
      } else if (e.command == "hold") {
        if (frame == e.frame) held_.insert(key_names().at(e.key));
        if (frame == end) held_.erase(key_names().at(e.key));
      } else if (e.command == "drag" || e.command == "rdrag") {
        const int button = e.command == "drag" ? GLFW_MOUSE_BUTTON_LEFT : GLFW_MOUSE_BUTTON_RIGHT;
        const double s = double(frame - e.frame) / double(e.frames);
        const double x = (e.x0 + s * (e.x1 - e.x0)) * width(),
                     y = (e.y0 + s * (e.y1 - e.y0)) * height();
        if (frame == e.frame) mouse_button(button, true, x, y);
        cursor(x, y);
        if (frame == end) mouse_button(button, false, x, y);
      }
    }
  }

  void advance() {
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

  void draw_scene(Renderer& renderer, int width, int height) {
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

  void panels() {
    ImGui::SetNextWindowPos(ImVec2(8, 8), ImGuiCond_FirstUseEver);
    ImGui::SetNextWindowSize(ImVec2(330, 0), ImGuiCond_FirstUseEver);
    ImGui::Begin("drape");
    // The 3D view takes the window right of the panel.
    x0_ = std::clamp(int(ImGui::GetWindowPos().x + ImGui::GetWindowSize().x) + 4, 0, width() / 2);
    ImGui::Text("%s  t = %.3f s  frame %d", base_.name.c_str(), sim_->state().time, sim_->frame());
    if (ImGui::Button(playing_ ? "Pause" : "Play")) playing_ = !playing_;
    ImGui::SameLine();
    if (ImGui::Button("Step")) step_once_ = true, playing_ = false;
    ImGui::SameLine();
    if (ImGui::Button("Reset")) reset_simulation();
    ImGui::SameLine();
    if (ImGui::Button("Help")) show_help_ = !show_help_;
    ImGui::SliderFloat("speed", &speed_, 0.1f, 4.0f, "%.2f x");
    if (!message_.empty()) ImGui::TextWrapped("%s", message_.c_str());

    if (ImGui::CollapsingHeader("Solver", ImGuiTreeNodeFlags_DefaultOpen)) {
      const std::vector<std::string> names = solver_names();
      int current =
          int(std::find(names.begin(), names.end(), edited_.simulation.solver) - names.begin());
      if (ImGui::BeginCombo("solver", edited_.simulation.solver.c_str())) {
        for (int k = 0; k < int(names.size()); ++k)
          if (ImGui::Selectable(names[std::size_t(k)].c_str(), k == current)) {
            edited_.simulation.solver = names[std::size_t(k)];
            dirty_ = true;
          }
        ImGui::EndCombo();
      }
      dirty_ |= ImGui::SliderInt("substeps", &edited_.simulation.substeps, 1, 400);
      if (edited_.simulation.solver == "xpbd")
        dirty_ |= ImGui::SliderInt("iterations", &edited_.simulation.iterations, 1, 50);
      ImGui::Text("dt = %.3g s", edited_.simulation.dt());
    }
    if (ImGui::CollapsingHeader("Material", ImGuiTreeNodeFlags_DefaultOpen)) {
      MaterialSettings& m = edited_.material;
      const auto slider = [&](const char* label, double& v, double lo, double hi,
                              const char* format) {
        float f = float(v);
        if (ImGui::SliderFloat(label, &f, float(lo), float(hi), format,
                               ImGuiSliderFlags_Logarithmic)) {
          v = f;
          dirty_ = true;
        }
      };
      slider("density kg/m2", m.density, 0.01, 2.0, "%.3f");
      slider("stretch warp N/m", m.stretch_warp, 10.0, 1e5, "%.0f");
      slider("stretch weft N/m", m.stretch_weft, 10.0, 1e5, "%.0f");
      slider("shear N/m", m.shear, 1.0, 1e4, "%.1f");
      if (m.bending == BendingModel::kDihedral) {
        slider("bend warp N*m", m.bend_warp, 1e-8, 1e-2, "%.2e");
        slider("bend weft N*m", m.bend_weft, 1e-8, 1e-2, "%.2e");
      } else {
        slider("bend springs N/m", m.bend_spring, 0.01, 1e3, "%.2f");
      }
      slider("damping N*s/m", m.damping, 1e-5, 1.0, "%.4f");
      slider("drag", m.drag, 0.0001, 2.0, "%.4f");
    }
    if (ImGui::CollapsingHeader("Display", ImGuiTreeNodeFlags_DefaultOpen)) {
      ImGui::Checkbox("wireframe (W)", &draw_.wireframe);
      ImGui::SameLine();
      ImGui::Checkbox("springs (S)", &draw_.springs);
      ImGui::Checkbox("pinned (P)", &draw_.pinned);
      ImGui::SameLine();
      ImGui::Checkbox("strain (T)", &draw_.strain);
      ImGui::Checkbox("shadows", &draw_.shadows);
      float scale = float(draw_.strain_scale * 100.0);
      if (ImGui::SliderFloat("red at strain %", &scale, 0.5f, 50.0f, "%.1f"))
        draw_.strain_scale = scale / 100.0;
      if (ImGui::Button("Fit view (F)")) fit_view();
      ImGui::SameLine();
      if (ImGui::Button("Reset view (Home)")) orbit_ = home_;
    }
    if (ImGui::CollapsingHeader("Move (arrows, PgUp/PgDn)", ImGuiTreeNodeFlags_DefaultOpen)) {
      const auto& names = selection_names();
      ImGui::Combo("moves (Tab)", &selection_, names.data(), int(names.size()));
      ImGui::SliderFloat("speed m/s", &move_speed_, 0.01f, 2.0f, "%.2f");
      ImGui::Text("%zu particles", selected().size());
    }
    if (ImGui::CollapsingHeader("Statistics", ImGuiTreeNodeFlags_DefaultOpen)) {
      ImGui::Text("step %.2f ms/frame, display %.0f fps", step_ms_, ImGui::GetIO().Framerate);
      ImGui::Text("energy J: kinetic %.4g  elastic %.4g", stats_.kinetic, stats_.elastic);
      ImGui::Text("          total %.4g", stats_.total);
      ImGui::Text("max strain %.4f  broken springs %zu", stats_.max_strain, stats_.broken_springs);
      ImGui::Text("penetrations %zu  self-intersections %zu", stats_.collider_penetrations,
                  stats_.self_intersections);
      ImGui::Text("pieces %zu  edges cut %zu", stats_.pieces, edges_cut_);
      for (auto [label, series] :
           {std::pair{"kinetic", &kinetic_}, {"elastic", &elastic_}, {"total", &total_}})
        if (!series->empty())
          ImGui::PlotLines(label, series->data(), int(series->size()), 0, nullptr, FLT_MAX, FLT_MAX,
                           ImVec2(0, 40));
    }
    if (recording_)
      ImGui::TextColored(ImVec4(1, 0.3f, 0.3f, 1), "recording to %s", record_dir_.c_str());
    ImGui::End();

    if (show_help_) {
      ImGui::SetNextWindowPos(ImVec2(float(width()) - 420.0f, 8), ImGuiCond_FirstUseEver);
      ImGui::Begin("Help (H)", &show_help_, ImGuiWindowFlags_AlwaysAutoResize);
      ImGui::TextUnformatted(
          "Left drag on the cloth    grab a particle and pull it\n"
          "Left drag elsewhere       orbit\n"
          "Shift+left / middle drag  pan\n"
          "Wheel                     zoom\n"
          "Right drag on the cloth   cut it along the path\n"
          "Space  play / pause       N  one frame\n"
          "R      reset the cloth    F  fit view   Home  reset view\n"
          "W wireframe  S springs  P pinned  T strain colours\n"
          "X      pin / unpin the particle under the cursor\n"
          "Tab    choose what the arrows move (pinned set, corners, last grabbed)\n"
          "Arrows, PgUp/PgDn  move it across, along and up the view\n"
          "C      screenshot (PNG)   V  start / stop recording frames\n"
          "H, F1  this help          Esc  quit");
      ImGui::End();
    }
  }

  // After the frame is drawn, before it is shown.
  void capture(int width, int height) {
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

  void summary(int frames) const {
    fmt::print(
        "drape view: {} frames shown, t = {:.3f} s; {} grab{}, {} edge{} cut, {} pin{} changed\n",
        frames, sim_->state().time, grabs_, grabs_ == 1 ? "" : "s", edges_cut_,
        edges_cut_ == 1 ? "" : "s", pins_changed_, pins_changed_ == 1 ? "" : "s");
  }

  void set_script(std::vector<ScriptEvent> s) { script_ = std::move(s); }
  bool wants_rebuild() const { return dirty_; }

  // Settings changed in the panels: a new simulation that continues from the current state.
  void rebuild() {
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

 private:
  enum class Drag { kNone, kGrab, kOrbit, kPan, kCut };
  struct Orbit {
    Vec3 target = Vec3::Zero();
    double distance = 3.0, yaw = 0.0, pitch = 0.3, fov = 35.0;
    Vec3 up = Vec3::UnitY(), front = Vec3::UnitZ();
  };

  int width() const {
    int w = 0, h = 0;
    glfwGetFramebufferSize(window_, &w, &h);
    return std::max(w, 1);
  }
  int height() const {
    int w = 0, h = 0;
    glfwGetFramebufferSize(window_, &w, &h);
    return std::max(h, 1);
  }

  void set_orbit(const RenderCamera& c) {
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

  RenderCamera camera() const {
    RenderCamera c;
    const Vec3 side = orbit_.up.cross(orbit_.front);
    const Vec3 dir = std::cos(orbit_.pitch) *
                         (std::cos(orbit_.yaw) * orbit_.front + std::sin(orbit_.yaw) * side) +
                     std::sin(orbit_.pitch) * orbit_.up;
    c.target = orbit_.target;
    c.eye = orbit_.target + orbit_.distance * dir;
    c.up = orbit_.up;
    c.fov = orbit_.fov;
    return c;
  }

  Vec3 ray(double x, double y) const {
    return pixel_ray(camera(), view_width(), height(), x - x0_, y);
  }
  int view_width() const { return std::max(width() - x0_, 1); }

  Vec3 position(std::int32_t p) const {
    const State& s = sim_->state();
    return Vec3(s.x[std::size_t(p)], s.y[std::size_t(p)], s.z[std::size_t(p)]);
  }

  void fit_view() {
    RenderScene scene;
    set_cloth(scene, *sim_, DrawOptions{});
    const double radius = std::max(0.5 * (scene.hi - scene.lo).norm(), 0.05);
    orbit_.target = 0.5 * (scene.lo + scene.hi);
    const double half = 0.5 * orbit_.fov * std::numbers::pi / 180.0;
    const double aspect = double(view_width()) / double(height());
    orbit_.distance = 1.15 * radius / std::sin(std::atan(std::min(1.0, aspect) * std::tan(half)));
  }

  void reset_simulation() {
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

  static const std::vector<const char*>& selection_names() {
    static const std::vector<const char*> names = {"pinned particles",    "corner top-left",
                                                   "corner top-right",    "corner bottom-left",
                                                   "corner bottom-right", "last grabbed"};
    return names;
  }

  std::vector<std::int32_t> selected() const {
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

  // Held arrows and page keys move the selection, for one frame at a time.
  void move_selection() {
    if (failed_ || !(playing_ || step_once_)) return;
    const RenderCamera cam = camera();
    Vec3 forward = cam.target - cam.eye;
    forward -= forward.dot(cam.up) * cam.up;
    if (forward.norm() < 1e-9) forward = cam.up.unitOrthogonal();
    forward.normalize();
    const Vec3 right = forward.cross(cam.up);
    Vec3 d = Vec3::Zero();
    if (held_.contains(GLFW_KEY_RIGHT)) d += right;
    if (held_.contains(GLFW_KEY_LEFT)) d -= right;
    if (held_.contains(GLFW_KEY_UP)) d += forward;
    if (held_.contains(GLFW_KEY_DOWN)) d -= forward;
    if (held_.contains(GLFW_KEY_PAGE_UP)) d += cam.up;
    if (held_.contains(GLFW_KEY_PAGE_DOWN)) d -= cam.up;
    if (d.norm() == 0.0) return;
    const std::vector<std::int32_t> particles = selected();
    if (particles.empty()) return;
    sim_->move(particles, double(move_speed_) * d.normalized(),
               1.0 / double(sim_->settings().simulation.fps));
  }

  void toggle_recording() {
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

  ViewOptions options_;
  GLFWwindow* window_;
  Settings base_, edited_;
  ColliderGeometry colliders_;
  std::unique_ptr<Simulation> sim_;
  std::vector<ScriptEvent> script_;
  Orbit orbit_, home_;
  DrawOptions draw_;
  Drag drag_ = Drag::kNone;
  double last_x_ = 0, last_y_ = 0, cursor_x_ = 0, cursor_y_ = 0;
  std::int32_t grab_particle_ = -1, last_grabbed_ = -1;
  Vec3 grab_plane_point_ = Vec3::Zero(), grab_start_ = Vec3::Zero();
  bool cut_has_point_ = false;
  Vec3 cut_point_ = Vec3::Zero();
  double max_cut_jump_ = 0.05;  // m
  int x0_ = 340;                // the 3D view's left edge (right of the panel), pixels
  std::set<int> held_;
  bool playing_ = true, step_once_ = false, failed_ = false, dirty_ = false;
  float speed_ = 1.0f, move_speed_ = 0.3f;
  double speed_budget_ = 0.0;
  int selection_ = 0;
  bool show_help_ = false, screenshot_requested_ = false, recording_ = false;
  std::string record_dir_, message_;
  int recorded_ = 0;
  std::size_t grabs_ = 0, edges_cut_ = 0, pins_changed_ = 0;
  double step_ms_ = 0.0;
  FrameStats stats_;
  std::chrono::steady_clock::time_point last_stats_{};
  std::vector<float> kinetic_, elastic_, total_;
};

Viewer* the_viewer = nullptr;  // for the GLFW callbacks

void on_mouse_button(GLFWwindow* w, int button, int action, int mods) {
  ImGui_ImplGlfw_MouseButtonCallback(w, button, action, mods);
  if (action == GLFW_PRESS && ImGui::GetIO().WantCaptureMouse) return;
  double x = 0, y = 0;
  glfwGetCursorPos(w, &x, &y);
  int ww = 0, wh = 0, fw = 0, fh = 0;  // window to framebuffer pixels (HiDPI)
  glfwGetWindowSize(w, &ww, &wh);
  glfwGetFramebufferSize(w, &fw, &fh);
  the_viewer->mouse_button(button, action == GLFW_PRESS, x * fw / std::max(ww, 1),
                           y * fh / std::max(wh, 1));
}

void on_cursor(GLFWwindow* w, double x, double y) {
  int ww = 0, wh = 0, fw = 0, fh = 0;
  glfwGetWindowSize(w, &ww, &wh);
  glfwGetFramebufferSize(w, &fw, &fh);
  the_viewer->cursor(x * fw / std::max(ww, 1), y * fh / std::max(wh, 1));
}

void on_scroll(GLFWwindow* w, double dx, double dy) {
  ImGui_ImplGlfw_ScrollCallback(w, dx, dy);
  if (!ImGui::GetIO().WantCaptureMouse) the_viewer->scroll(dy);
}

void on_key(GLFWwindow* w, int key, int scancode, int action, int mods) {
  ImGui_ImplGlfw_KeyCallback(w, key, scancode, action, mods);
  if (action == GLFW_REPEAT) return;
  if (action == GLFW_PRESS && ImGui::GetIO().WantCaptureKeyboard) return;
  the_viewer->key(key, action == GLFW_PRESS);
}

void on_char(GLFWwindow* w, unsigned int c) {
  ImGui_ImplGlfw_CharCallback(w, c);
}

void on_glfw_error(int code, const char* text) {
  fmt::print(stderr, "drape view: GLFW error {:#x}: {}\n", code, text);
}

}  // namespace

int view(const ViewOptions& o) {
  std::vector<ScriptEvent> script;
  if (!o.script.empty()) script = read_script(o.script);
  // The scene is read before any window opens, so that a bad scene fails the same way as in
  // `drape run`.
  (void)load_scene(o.scene, Viewer::overrides(o.sets));
  glfwSetErrorCallback(on_glfw_error);
  if (!glfwInit())
    throw Error(ErrorKind::kIo,
                fmt::format("drape view needs a display{}; on a machine without one run it under "
                            "xvfb-run, or make pictures with `drape run --render` or `drape "
                            "render`",
                            std::getenv("DISPLAY") ? "" : " (DISPLAY is not set)"));
  struct Terminate {
    ~Terminate() { glfwTerminate(); }
  } terminate;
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

  IMGUI_CHECKVERSION();
  ImGui::CreateContext();
  ImGui::GetIO().IniFilename = nullptr;  // no imgui.ini left in the user's folder
  ImGui::StyleColorsDark();
  ImGui_ImplGlfw_InitForOpenGL(window, false);
  ImGui_ImplOpenGL3_Init("#version 330 core");
  struct ImGuiDown {
    ~ImGuiDown() {
      ImGui_ImplOpenGL3_Shutdown();
      ImGui_ImplGlfw_Shutdown();
      ImGui::DestroyContext();
    }
  } imgui_down;

  Viewer viewer(o, window);
  viewer.set_script(std::move(script));
  the_viewer = &viewer;
  glfwSetMouseButtonCallback(window, on_mouse_button);
  glfwSetCursorPosCallback(window, on_cursor);
  glfwSetScrollCallback(window, on_scroll);
  glfwSetKeyCallback(window, on_key);
  glfwSetCharCallback(window, on_char);

  int frame = 0;
  {
    Renderer renderer;
    while (!glfwWindowShouldClose(window)) {
      glfwPollEvents();
      viewer.play_script(frame);
      if (viewer.wants_rebuild()) viewer.rebuild();
      viewer.advance();
      int w = 0, h = 0;
      glfwGetFramebufferSize(window, &w, &h);
      if (w > 0 && h > 0) {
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
      glfwSwapBuffers(window);
      ++frame;
      if (o.frames > 0 && frame >= o.frames) break;
    }
  }
  the_viewer = nullptr;
  viewer.summary(frame);
  glfwDestroyWindow(window);
  return 0;
}

}  // namespace drape::cli
