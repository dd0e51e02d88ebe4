// Pictures of a simulation: the scene to draw (cloth, colliders, ground), a camera, and an
// OpenGL 3.3 renderer shared by the viewer (in a window) and by headless rendering (an EGL
// context with no display, on Mesa's software rasteriser where there is no GPU).
#pragma once

#include <drape/output.h>
#include <drape/settings.h>
#include <drape/simulation.h>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace drape {

// What to draw besides the shaded surfaces.
struct DrawOptions {
  bool wireframe = false;     // the cloth's triangle edges over its surface
  bool springs = false;       // every spring as a line (overstretched ones red)
  bool pinned = false;        // pinned particles as dots
  bool strain = false;        // cloth coloured by the strain of its springs
  double strain_scale = 0.1;  // strain drawn red (10 %); 0 is blue
  bool shadows = true;
};

// A triangle mesh in world coordinates (m), with smooth per-vertex normals.
struct RenderMesh {
  std::vector<float> positions;         // 3 per vertex
  std::vector<float> normals;           // 3 per vertex, unit
  std::vector<float> colors;            // 3 per vertex (RGB in [0, 1]), or empty: one colour
  std::vector<std::int32_t> triangles;  // 3 indices per triangle
};

// One picture's content.
struct RenderScene {
  RenderMesh cloth;
  std::vector<RenderMesh> solids;  // colliders other than planes, posed at the picture's time
  struct Plane {
    Vec3 point, normal;
  };
  std::vector<Plane> planes;       // plane colliders, drawn as a ground with a grid
  std::vector<float> lines;        // line segments: 2 points of 3 floats each
  std::vector<float> line_colors;  // 3 per line point
  std::vector<float> points;       // dots (pinned particles), 3 floats each
  Vec3 lo{0, 0, 0}, hi{0, 0, 0};   // bounds of the cloth and the solids (m)
};

// Smooth normals of a mesh's triangles (area-weighted), into mesh.normals.
void compute_normals(RenderMesh& mesh);

// A scene's colliders, tessellated once in their own frames (meshes read once) and posed for
// each picture. Throws Error(kInput) for a collider mesh that cannot be read, as the
// simulation would.
class ColliderGeometry {
 public:
  explicit ColliderGeometry(const Settings& settings);
  ~ColliderGeometry();
  ColliderGeometry(const ColliderGeometry&) = delete;
  ColliderGeometry& operator=(const ColliderGeometry&) = delete;
  // The colliders at time t: planes as planes, every other shape as a mesh.
  void add_to(RenderScene& scene, double t) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The same for one picture: ColliderGeometry(settings).add_to(scene, t).
void add_colliders(RenderScene& scene, const Settings& settings, double t);
// The cloth as the simulation has it now (the faces not torn), and the options' extras.
void set_cloth(RenderScene& scene, const Simulation& sim, const DrawOptions& options);
// The cloth from positions and faces (an OBJ frame written by `drape run`).
void set_cloth(RenderScene& scene, const std::vector<Vec3>& positions,
               const std::vector<std::int32_t>& triangles);
// Bounds of the cloth and solids, into scene.lo / scene.hi.
void update_bounds(RenderScene& scene);

struct RenderCamera {
  Vec3 eye{0.0, 1.0, 3.0};
  Vec3 target{0.0, 1.0, 0.0};
  Vec3 up{0.0, 1.0, 0.0};
  double fov = 35.0;  // degrees, vertical
};

// The scene's [render] camera, or one that frames the bounds from the front and above, with
// "up" opposite to gravity.
RenderCamera default_camera(const Settings& settings, const RenderScene& scene, double aspect);
// Pixel (x right, y down) of a world point in a picture of width x height; false when it is
// behind the camera.
bool project(const RenderCamera& camera, int width, int height, const Vec3& p, double& px,
             double& py);
// The ray through pixel (px, py): origin = the eye, unit direction.
Vec3 pixel_ray(const RenderCamera& camera, int width, int height, double px, double py);

// Draws with OpenGL 3.3 core into the bound framebuffer. Needs a current context; create one
// Renderer per context.
class Renderer {
 public:
  Renderer();
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;
  // Into the viewport of width x height pixels whose lower-left corner is at (x0, 0).
  void draw(const RenderScene& scene, const RenderCamera& camera, const RenderSettings& look,
            const DrawOptions& options, int width, int height, int x0 = 0);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Rendering with no display: an EGL context on Mesa's surfaceless platform and a multisampled
// framebuffer of the given size. Throws Error(kIo) when no such context can be made.
class OffscreenRenderer {
 public:
  OffscreenRenderer(int width, int height, int samples);
  ~OffscreenRenderer();
  OffscreenRenderer(const OffscreenRenderer&) = delete;
  OffscreenRenderer& operator=(const OffscreenRenderer&) = delete;
  Image render(const RenderScene& scene, const RenderCamera& camera, const RenderSettings& look,
               const DrawOptions& options);
  int width() const { return width_; }
  int height() const { return height_; }

 private:
  struct Context;
  std::unique_ptr<Context> context_;
  std::unique_ptr<Renderer> renderer_;
  int width_, height_;
};

}  // namespace drape
