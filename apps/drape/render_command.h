// Pictures from the command line: `drape render`, `drape run --render` and the preview
// picture every run ends with (apps/drape/render_command.cpp).
#pragma once

#include <drape/render.h>

#include <CLI/CLI.hpp>
#include <filesystem>
#include <memory>
#include <string>

namespace drape::cli {

// Adds `render` and its options to `parent` (command.h).
void add_render_command(CLI::App& parent);

// Renders frames of a running simulation into DIR/render/frame_NNNN.png with one camera.
class FrameRenderer {
 public:
  FrameRenderer(const Settings& settings, const Simulation& sim, int width, int height);
  ~FrameRenderer();
  Image render(const Simulation& sim);
  // The cloth as read from an OBJ frame, at time t.
  Image render(const std::vector<Vec3>& positions, const std::vector<std::int32_t>& triangles,
               double t);

 private:
  Settings settings_;
  ColliderGeometry colliders_;
  RenderCamera camera_;
  std::unique_ptr<OffscreenRenderer> renderer_;
};

// DIR/render/frame_*.png into DIR/video.mp4 with ffmpeg; false (and a warning) when ffmpeg is
// missing or fails.
bool encode_video(const std::filesystem::path& dir, double fps);

// The preview picture of the simulation's current state; a warning instead of an error when no
// OpenGL context can be made (the run's other outputs stand).
void write_preview(const Settings& settings, const Simulation& sim,
                   const std::filesystem::path& file);

}  // namespace drape::cli
