// The viewer's Dear ImGui panels: one window of collapsible sections on the left (playback,
// solver, material, display, move, statistics) and the help window. A change to the solver or
// the material marks the simulation for a rebuild that continues from the current state.
#include "viewer_state.h"

#include <drape/drape.h>

#include <fmt/format.h>
#include <imgui.h>
#include <algorithm>
#include <cfloat>

namespace drape::cli {

void Viewer::panels() {
  ImGui::SetNextWindowPos(ImVec2(8, 8), ImGuiCond_FirstUseEver);
  ImGui::SetNextWindowSize(ImVec2(330, 0), ImGuiCond_FirstUseEver);
  ImGui::Begin("drape");
  // The 3D view takes the window right of the panel.
  x0_ = std::clamp(int(ImGui::GetWindowPos().x + ImGui::GetWindowSize().x) + 4, 0, width() / 2);
  ImGui::Text("%s  t = %.3f s  frame %d", base_.name.c_str(), sim_->state().time, sim_->frame());
  playback_panel();
  if (ImGui::CollapsingHeader("Solver", ImGuiTreeNodeFlags_DefaultOpen)) solver_panel();
  if (ImGui::CollapsingHeader("Material", ImGuiTreeNodeFlags_DefaultOpen)) material_panel();
  if (ImGui::CollapsingHeader("Display", ImGuiTreeNodeFlags_DefaultOpen)) display_panel();
  if (ImGui::CollapsingHeader("Move (arrows, PgUp/PgDn)", ImGuiTreeNodeFlags_DefaultOpen))
    move_panel();
  if (ImGui::CollapsingHeader("Statistics", ImGuiTreeNodeFlags_DefaultOpen)) statistics_panel();
  if (recording_)
    ImGui::TextColored(ImVec4(1, 0.3f, 0.3f, 1), "recording to %s", record_dir_.c_str());
  ImGui::End();
  if (show_help_) help_window();
}

// Play, step, reset, help, the speed, and the last message (a tear, an error, a screenshot).
void Viewer::playback_panel() {
  if (ImGui::Button(playing_ ? "Pause" : "Play")) playing_ = !playing_;
  ImGui::SameLine();
  if (ImGui::Button("Step")) step_once_ = true, playing_ = false;
  ImGui::SameLine();
  if (ImGui::Button("Reset")) reset_simulation();
  ImGui::SameLine();
  if (ImGui::Button("Help")) show_help_ = !show_help_;
  ImGui::SliderFloat("speed", &speed_, 0.1f, 4.0f, "%.2f x");
  if (!message_.empty()) ImGui::TextWrapped("%s", message_.c_str());
}

void Viewer::solver_panel() {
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
  // 0 is "auto": the solver's own step (solvers/step_choice.cpp), shown below as dt.
  dirty_ |= ImGui::SliderInt("substeps (0 = auto)", &edited_.simulation.substeps, 0, 400);
  if (const SolverTraits* t = find_solver(edited_.simulation.solver);
      t != nullptr && t->iterations == SolverIterations::kSweeps)
    dirty_ |= ImGui::SliderInt("iterations", &edited_.simulation.iterations, 1, 50);
  ImGui::Text("dt = %.3g s (%d substeps)", sim_->dt(), sim_->resolved().substeps);
}

void Viewer::material_panel() {
  MaterialSettings& m = edited_.material;
  const auto slider = [&](const char* label, double& v, double lo, double hi, const char* format) {
    float f = float(v);
    if (ImGui::SliderFloat(label, &f, float(lo), float(hi), format, ImGuiSliderFlags_Logarithmic)) {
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

void Viewer::display_panel() {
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

void Viewer::move_panel() {
  const auto& names = selection_names();
  ImGui::Combo("moves (Tab)", &selection_, names.data(), int(names.size()));
  ImGui::SliderFloat("speed m/s", &move_speed_, 0.01f, 2.0f, "%.2f");
  ImGui::Text("%zu particles", selected().size());
}

void Viewer::statistics_panel() {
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

void Viewer::help_window() {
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

const std::vector<const char*>& Viewer::selection_names() {
  static const std::vector<const char*> names = {"pinned particles",    "corner top-left",
                                                 "corner top-right",    "corner bottom-left",
                                                 "corner bottom-right", "last grabbed"};
  return names;
}

}  // namespace drape::cli
