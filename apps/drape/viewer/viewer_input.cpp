// The viewer's input: mouse, keys and a script of timed inputs, all turned into library calls
// (grab, move, pin, cut) or camera moves. A script plays through the same handlers as the mouse
// and keys, so that a run under Xvfb tests what a user would do.
#include "viewer_state.h"

#include <drape/drape.h>

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <backends/imgui_impl_glfw.h>
#include <fmt/format.h>
#include <imgui.h>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>

namespace drape::cli {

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

void Viewer::mouse_button(int button, bool pressed, double x, double y) {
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

void Viewer::cursor(double x, double y) {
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

void Viewer::scroll(double dy) {
  orbit_.distance *= std::pow(0.9, dy);
}

void Viewer::key(int key, bool pressed) {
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

void Viewer::play_script(int frame) {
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

// Held arrows and page keys move the selection, for one frame at a time.
void Viewer::move_selection() {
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

namespace {

// The viewer a window's events go to, set by install_input_callbacks.
Viewer* viewer_of(GLFWwindow* w) {
  return static_cast<Viewer*>(glfwGetWindowUserPointer(w));
}

void on_mouse_button(GLFWwindow* w, int button, int action, int mods) {
  ImGui_ImplGlfw_MouseButtonCallback(w, button, action, mods);
  if (action == GLFW_PRESS && ImGui::GetIO().WantCaptureMouse) return;
  double x = 0, y = 0;
  glfwGetCursorPos(w, &x, &y);
  int ww = 0, wh = 0, fw = 0, fh = 0;  // window to framebuffer pixels (HiDPI)
  glfwGetWindowSize(w, &ww, &wh);
  glfwGetFramebufferSize(w, &fw, &fh);
  viewer_of(w)->mouse_button(button, action == GLFW_PRESS, x * fw / std::max(ww, 1),
                             y * fh / std::max(wh, 1));
}

void on_cursor(GLFWwindow* w, double x, double y) {
  int ww = 0, wh = 0, fw = 0, fh = 0;
  glfwGetWindowSize(w, &ww, &wh);
  glfwGetFramebufferSize(w, &fw, &fh);
  viewer_of(w)->cursor(x * fw / std::max(ww, 1), y * fh / std::max(wh, 1));
}

void on_scroll(GLFWwindow* w, double dx, double dy) {
  ImGui_ImplGlfw_ScrollCallback(w, dx, dy);
  if (!ImGui::GetIO().WantCaptureMouse) viewer_of(w)->scroll(dy);
}

void on_key(GLFWwindow* w, int key, int scancode, int action, int mods) {
  ImGui_ImplGlfw_KeyCallback(w, key, scancode, action, mods);
  if (action == GLFW_REPEAT) return;
  if (action == GLFW_PRESS && ImGui::GetIO().WantCaptureKeyboard) return;
  viewer_of(w)->key(key, action == GLFW_PRESS);
}

void on_char(GLFWwindow* w, unsigned int c) {
  ImGui_ImplGlfw_CharCallback(w, c);
}

}  // namespace

void install_input_callbacks(GLFWwindow* window, Viewer* viewer) {
  glfwSetWindowUserPointer(window, viewer);
  glfwSetMouseButtonCallback(window, on_mouse_button);
  glfwSetCursorPosCallback(window, on_cursor);
  glfwSetScrollCallback(window, on_scroll);
  glfwSetKeyCallback(window, on_key);
  glfwSetCharCallback(window, on_char);
}

}  // namespace drape::cli
