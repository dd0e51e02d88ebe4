// The viewer's state, shared by its three parts: the window loop (viewer.cpp), mouse, keys and
// scripted input (viewer_input.cpp) and the Dear ImGui panels (viewer_panels.cpp). Private to
// `drape view`; view_command.cpp sees only viewer.h.
#pragma once

#include "viewer.h"

#include <drape/drape.h>
#include <drape/render.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

struct GLFWwindow;

namespace drape::cli {

// One timed input of a --script file.
struct ScriptEvent {
  int frame = 0;
  std::string command;                    // drag, rdrag, key, hold
  double x0 = 0, y0 = 0, x1 = 0, y1 = 0;  // window fractions
  int frames = 1;                         // drag and hold length
  std::string key;
};

// The key names a script may use, and their GLFW codes (viewer_input.cpp).
const std::map<std::string, int>& key_names();
std::vector<ScriptEvent> read_script(const std::string& path);

class Viewer {
 public:
  Viewer(const ViewOptions& o, GLFWwindow* window);
  static std::vector<Override> overrides(const std::vector<std::string>& sets);

  // Input (viewer_input.cpp): positions are framebuffer pixels from the window's top left.
  void mouse_button(int button, bool pressed, double x, double y);
  void cursor(double x, double y);
  void scroll(double dy);
  void key(int key, bool pressed);
  void play_script(int frame);

  // The frame (viewer.cpp), in the order the window loop calls them.
  bool wants_rebuild() const { return dirty_; }
  void rebuild();
  void advance();
  void draw_scene(Renderer& renderer, int width, int height);
  void panels();  // viewer_panels.cpp
  void capture(int width, int height);
  void summary(int frames) const;

  void set_script(std::vector<ScriptEvent> s) { script_ = std::move(s); }

 private:
  enum class Drag { kNone, kGrab, kOrbit, kPan, kCut };
  struct Orbit {
    Vec3 target = Vec3::Zero();
    double distance = 3.0, yaw = 0.0, pitch = 0.3, fov = 35.0;
    Vec3 up = Vec3::UnitY(), front = Vec3::UnitZ();
  };

  // The window and the camera (viewer.cpp).
  int width() const;
  int height() const;
  int view_width() const { return std::max(width() - x0_, 1); }
  void set_orbit(const RenderCamera& c);
  RenderCamera camera() const;
  Vec3 ray(double x, double y) const;
  Vec3 position(std::int32_t p) const;
  void fit_view();
  void reset_simulation();
  std::vector<std::int32_t> selected() const;
  void toggle_recording();

  // Held arrows and page keys (viewer_input.cpp).
  void move_selection();

  // The panels (viewer_panels.cpp).
  static const std::vector<const char*>& selection_names();
  void playback_panel();
  void solver_panel();
  void material_panel();
  void display_panel();
  void move_panel();
  void statistics_panel();
  void help_window();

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

// Routes the window's mouse, key and scroll events to `viewer` (through the window's user
// pointer), after Dear ImGui has seen them (viewer_input.cpp).
void install_input_callbacks(GLFWwindow* window, Viewer* viewer);

}  // namespace drape::cli
