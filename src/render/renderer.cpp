// The OpenGL 3.3 core renderer: two-sided shaded cloth, colliders, a ground with a grid, a
// soft shadow from one key light (a shadow map filtered over 5 x 5 taps), and lines and dots
// for springs, wireframe and pins. The viewer and headless rendering both draw with it.
#include <drape/error.h>
#include <drape/render.h>

#include <epoxy/gl.h>
#include <fmt/format.h>
#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

namespace drape {

namespace {

using Mat4 = Eigen::Matrix4f;

Mat4 look_at(const Vec3& eye, const Vec3& target, const Vec3& up_hint) {
  const Eigen::Vector3f f = (target - eye).normalized().cast<float>();
  const Eigen::Vector3f r = f.cross(up_hint.cast<float>()).normalized();
  const Eigen::Vector3f u = r.cross(f);
  Mat4 m = Mat4::Identity();
  m.row(0) << r.x(), r.y(), r.z(), -r.dot(eye.cast<float>());
  m.row(1) << u.x(), u.y(), u.z(), -u.dot(eye.cast<float>());
  m.row(2) << -f.x(), -f.y(), -f.z(), f.dot(eye.cast<float>());
  return m;
}

Mat4 perspective(double fov_degrees, double aspect, double near, double far) {
  const double f = 1.0 / std::tan(0.5 * fov_degrees * std::numbers::pi / 180.0);
  Mat4 m = Mat4::Zero();
  m(0, 0) = float(f / aspect);
  m(1, 1) = float(f);
  m(2, 2) = float((far + near) / (near - far));
  m(2, 3) = float(2.0 * far * near / (near - far));
  m(3, 2) = -1.0f;
  return m;
}

Mat4 orthographic(double half, double near, double far) {
  Mat4 m = Mat4::Identity();
  m(0, 0) = m(1, 1) = float(1.0 / half);
  m(2, 2) = float(-2.0 / (far - near));
  m(2, 3) = float(-(far + near) / (far - near));
  return m;
}

constexpr const char* kLitVertex = R"(#version 330 core
layout(location = 0) in vec3 a_position;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in vec3 a_color;
uniform mat4 u_view_projection;
uniform mat4 u_light_matrix;
out vec3 v_position;
out vec3 v_normal;
out vec3 v_color;
out vec4 v_light;
void main() {
  v_position = a_position;
  v_normal = a_normal;
  v_color = a_color;
  v_light = u_light_matrix * vec4(a_position, 1.0);
  gl_Position = u_view_projection * vec4(a_position, 1.0);
}
)";

// u_mode: 0 cloth in front/back colours, 1 cloth in vertex colours, 2 solid, 3 ground grid.
constexpr const char* kLitFragment = R"(#version 330 core
in vec3 v_position;
in vec3 v_normal;
in vec3 v_color;
in vec4 v_light;
uniform int u_mode;
uniform vec3 u_eye;
uniform vec3 u_light_dir;
uniform vec3 u_up;
uniform vec3 u_front;
uniform vec3 u_back;
uniform vec3 u_solid;
uniform vec3 u_background;
uniform vec3 u_grid_u;
uniform vec3 u_grid_v;
uniform vec3 u_grid_origin;
uniform vec3 u_grid_centre;
uniform float u_grid_spacing;
uniform float u_fade;
uniform int u_shadows;
uniform sampler2DShadow u_shadow_map;
out vec4 frag_color;

float lit_fraction(vec3 n) {
  if (u_shadows == 0) return 1.0;
  vec3 p = v_light.xyz / v_light.w * 0.5 + 0.5;
  if (p.x <= 0.0 || p.x >= 1.0 || p.y <= 0.0 || p.y >= 1.0 || p.z >= 1.0) return 1.0;
  float slope = 1.0 - abs(dot(n, u_light_dir));
  float bias = 0.0015 + 0.004 * slope;
  vec2 texel = 1.0 / vec2(textureSize(u_shadow_map, 0));
  float sum = 0.0;
  for (int i = -2; i <= 2; ++i)
    for (int j = -2; j <= 2; ++j)
      sum += texture(u_shadow_map, vec3(p.xy + vec2(i, j) * texel * 1.5, p.z - bias));
  return sum / 25.0;
}

// A grid line's coverage of the pixel, faded out where the cells get smaller than a few
// pixels (no moire towards the horizon).
float grid_line(vec2 coord) {
  vec2 w = fwidth(coord);
  vec2 g = abs(fract(coord - 0.5) - 0.5) / max(w, vec2(1e-6));
  float line = 1.0 - min(min(g.x, g.y), 1.0);
  return line * (1.0 - smoothstep(0.1, 0.35, max(w.x, w.y)));
}

void main() {
  vec3 n = normalize(v_normal);
  if (u_mode <= 1 && !gl_FrontFacing) n = -n;  // cloth is two-sided; solids and ground are not
  vec3 base;
  float shine = 0.08;
  if (u_mode == 0) {
    base = gl_FrontFacing ? u_front : u_back;
  } else if (u_mode == 1) {
    base = v_color;
  } else if (u_mode == 2) {
    base = u_solid;
    shine = 0.35;
  } else {
    vec3 d = v_position - u_grid_origin;
    vec2 c = vec2(dot(d, u_grid_u), dot(d, u_grid_v)) / u_grid_spacing;
    float fine = grid_line(c), coarse = grid_line(c / 10.0);
    base = mix(vec3(0.80, 0.80, 0.78), vec3(0.45, 0.46, 0.48), max(0.45 * fine, coarse));
    shine = 0.0;
  }
  vec3 l = normalize(u_light_dir);
  vec3 v = normalize(u_eye - v_position);
  float shadow = lit_fraction(n);
  float diffuse = max(dot(n, l), 0.0);
  float hemi = 0.5 + 0.5 * dot(n, u_up);
  vec3 ambient = mix(vec3(0.30, 0.28, 0.26), vec3(0.50, 0.55, 0.62), hemi);
  vec3 h = normalize(l + v);
  float specular = shine * pow(max(dot(n, h), 0.0), 40.0);
  vec3 color = base * (0.55 * ambient + 0.85 * diffuse * shadow) + specular * shadow;
  color = pow(color, vec3(1.0 / 1.6));
  if (u_mode == 3) {
    float d = length(v_position - u_grid_centre);
    color = mix(color, u_background, smoothstep(0.4 * u_fade, u_fade, d));
  }
  frag_color = vec4(color, 1.0);
}
)";

constexpr const char* kDepthVertex = R"(#version 330 core
layout(location = 0) in vec3 a_position;
uniform mat4 u_light_matrix;
void main() { gl_Position = u_light_matrix * vec4(a_position, 1.0); }
)";

constexpr const char* kDepthFragment = R"(#version 330 core
void main() {}
)";

constexpr const char* kLineVertex = R"(#version 330 core
layout(location = 0) in vec3 a_position;
layout(location = 2) in vec3 a_color;
uniform mat4 u_view_projection;
uniform float u_point_size;
out vec3 v_color;
void main() {
  v_color = a_color;
  gl_PointSize = u_point_size;
  gl_Position = u_view_projection * vec4(a_position, 1.0);
}
)";

constexpr const char* kLineFragment = R"(#version 330 core
in vec3 v_color;
out vec4 frag_color;
void main() { frag_color = vec4(v_color, 1.0); }
)";

GLuint compile(GLenum type, const char* text) {
  const GLuint s = glCreateShader(type);
  glShaderSource(s, 1, &text, nullptr);
  glCompileShader(s);
  GLint ok = 0;
  glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    std::array<char, 4096> log{};
    glGetShaderInfoLog(s, GLsizei(log.size()), nullptr, log.data());
    glDeleteShader(s);
    throw Error(ErrorKind::kIo, fmt::format("OpenGL: a shader did not compile: {}", log.data()));
  }
  return s;
}

GLuint link(const char* vertex, const char* fragment) {
  const GLuint v = compile(GL_VERTEX_SHADER, vertex), f = compile(GL_FRAGMENT_SHADER, fragment);
  const GLuint p = glCreateProgram();
  glAttachShader(p, v);
  glAttachShader(p, f);
  glLinkProgram(p);
  glDeleteShader(v);
  glDeleteShader(f);
  GLint ok = 0;
  glGetProgramiv(p, GL_LINK_STATUS, &ok);
  if (!ok) {
    std::array<char, 4096> log{};
    glGetProgramInfoLog(p, GLsizei(log.size()), nullptr, log.data());
    glDeleteProgram(p);
    throw Error(ErrorKind::kIo, fmt::format("OpenGL: a shader did not link: {}", log.data()));
  }
  return p;
}

// One vertex array with streamed positions, normals, colours and indices.
struct Buffer {
  GLuint vao = 0, position = 0, normal = 0, color = 0, index = 0;
  GLsizei count = 0;  // indices (or vertices when drawn without indices)

  void create() {
    glGenVertexArrays(1, &vao);
    glGenBuffers(1, &position);
    glGenBuffers(1, &normal);
    glGenBuffers(1, &color);
    glGenBuffers(1, &index);
  }
  void destroy() {
    glDeleteBuffers(1, &position);
    glDeleteBuffers(1, &normal);
    glDeleteBuffers(1, &color);
    glDeleteBuffers(1, &index);
    glDeleteVertexArrays(1, &vao);
  }
  static void attribute(GLuint location, GLuint buffer, const std::vector<float>& data) {
    if (data.empty()) {
      glDisableVertexAttribArray(location);
      return;
    }
    glBindBuffer(GL_ARRAY_BUFFER, buffer);
    glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(data.size() * sizeof(float)), data.data(),
                 GL_STREAM_DRAW);
    glEnableVertexAttribArray(location);
    glVertexAttribPointer(location, 3, GL_FLOAT, GL_FALSE, 0, nullptr);
  }
  void upload(const std::vector<float>& positions, const std::vector<float>& normals,
              const std::vector<float>& colors, const std::vector<std::int32_t>* indices) {
    glBindVertexArray(vao);
    attribute(0, position, positions);
    attribute(1, normal, normals);
    attribute(2, color, colors);
    if (indices) {
      glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, index);
      glBufferData(GL_ELEMENT_ARRAY_BUFFER, GLsizeiptr(indices->size() * sizeof(std::int32_t)),
                   indices->data(), GL_STREAM_DRAW);
      count = GLsizei(indices->size());
    } else {
      count = GLsizei(positions.size() / 3);
    }
  }
  void upload(const RenderMesh& m) { upload(m.positions, m.normals, m.colors, &m.triangles); }
  void draw_triangles() const {
    glBindVertexArray(vao);
    glDrawElements(GL_TRIANGLES, count, GL_UNSIGNED_INT, nullptr);
  }
};

constexpr int kShadowSize = 2048;

// A ground plane, drawn as a quad large enough to reach the horizon of the picture.
struct GroundQuad {
  std::vector<float> positions, normals;
  std::vector<std::int32_t> triangles;
  Vec3 centre, origin, u, v;  // the quad's centre; the grid's origin (fixed on the plane)
};

// What the passes of one picture share: the scene's extent, the key light and the projections.
struct Frame {
  Vec3 centre;                // of the scene's bounding box
  double radius = 0.0;        // of its bounding sphere, m (at least 5 cm)
  Vec3 up, light_dir;         // unit vectors
  double distance = 0.0;      // from the eye to the centre, m
  double ground_half = 0.0;   // half the side of a ground quad, m
  double grid_spacing = 0.0;  // of the ground's grid lines, m
  Mat4 light_matrix, view_projection;
};

Frame frame_for(const RenderScene& scene, const RenderCamera& camera, int width, int height) {
  Frame f;
  f.centre = 0.5 * (scene.lo + scene.hi);
  f.radius = std::max(0.5 * (scene.hi - scene.lo).norm(), 0.05);
  f.up = camera.up.normalized();
  const Vec3& up = f.up;
  // The key light: above, in front and to one side of the view.
  Vec3 view_dir = camera.eye - camera.target;
  view_dir -= view_dir.dot(up) * up;
  if (view_dir.norm() < 1e-9) view_dir = up.unitOrthogonal();
  view_dir.normalize();
  f.light_dir = (1.2 * up + 0.9 * view_dir + 0.5 * up.cross(view_dir)).normalized();
  f.distance = (camera.eye - f.centre).norm();
  f.ground_half = std::max(6.0 * f.radius, 2.0 * f.distance);
  // Grid cells of a power of ten near a thirtieth of the viewing distance (10 cm at 3 m), which
  // stays put while the cloth moves.
  f.grid_spacing = std::pow(
      10.0,
      std::floor(std::log10(std::max((camera.eye - camera.target).norm() / 3.0, 1e-3))) - 1.0);
  // The shadow map: an orthographic view from the light over the scene's bounding sphere.
  const Mat4 light_view = look_at(f.centre + 3.0 * f.radius * f.light_dir, f.centre,
                                  std::abs(f.light_dir.dot(up)) > 0.99 ? up.unitOrthogonal() : up);
  f.light_matrix = orthographic(1.2 * f.radius, 0.01 * f.radius, 6.0 * f.radius) * light_view;
  const double near = std::max(1e-3, 0.02 * f.radius);
  const double far = 4.0 * f.ground_half + 2.0 * f.distance;
  f.view_projection = perspective(camera.fov, double(width) / double(height), near, far) *
                      look_at(camera.eye, camera.target, up);
  return f;
}

std::vector<GroundQuad> ground_quads(const RenderScene& scene, const Frame& f) {
  std::vector<GroundQuad> grounds;
  for (const RenderScene::Plane& plane : scene.planes) {
    GroundQuad g;
    const Vec3 n = plane.normal.normalized();
    g.centre = f.centre - (f.centre - plane.point).dot(n) * n;
    g.origin = plane.point;
    g.u = (std::abs(n.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY()).cross(n).normalized();
    g.v = n.cross(g.u);
    for (int k = 0; k < 4; ++k) {
      const double su = (k == 1 || k == 2) ? 1.0 : -1.0, sv = k >= 2 ? 1.0 : -1.0;
      const Vec3 p = g.centre + f.ground_half * (su * g.u + sv * g.v);
      for (int c = 0; c < 3; ++c) {
        g.positions.push_back(float(p[c]));
        g.normals.push_back(float(n[c]));
      }
    }
    g.triangles = {0, 1, 2, 0, 2, 3};  // counter-clockwise seen from the normal's side
    grounds.push_back(std::move(g));
  }
  return grounds;
}

}  // namespace

struct Renderer::Impl {
  GLuint lit = 0, depth = 0, line = 0;
  GLuint shadow_texture = 0, shadow_fbo = 0;
  Buffer cloth, ground, lines, points;
  std::vector<Buffer> solids;  // one per solid of the scene, grown as needed

  Impl() {
    lit = link(kLitVertex, kLitFragment);
    depth = link(kDepthVertex, kDepthFragment);
    line = link(kLineVertex, kLineFragment);
    for (Buffer* b : {&cloth, &ground, &lines, &points}) b->create();
    glGenTextures(1, &shadow_texture);
    glBindTexture(GL_TEXTURE_2D, shadow_texture);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_DEPTH_COMPONENT24, kShadowSize, kShadowSize, 0,
                 GL_DEPTH_COMPONENT, GL_FLOAT, nullptr);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_COMPARE_MODE, GL_COMPARE_REF_TO_TEXTURE);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_COMPARE_FUNC, GL_LEQUAL);
    glGenFramebuffers(1, &shadow_fbo);
    glBindFramebuffer(GL_FRAMEBUFFER, shadow_fbo);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_TEXTURE_2D, shadow_texture, 0);
    glDrawBuffer(GL_NONE);
    glReadBuffer(GL_NONE);
    const GLenum status = glCheckFramebufferStatus(GL_FRAMEBUFFER);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    if (status != GL_FRAMEBUFFER_COMPLETE)
      throw Error(ErrorKind::kIo,
                  fmt::format("OpenGL: the shadow framebuffer is incomplete ({:#x})", status));
  }
  ~Impl() {
    for (Buffer* b : {&cloth, &ground, &lines, &points}) b->destroy();
    for (Buffer& b : solids) b.destroy();
    glDeleteFramebuffers(1, &shadow_fbo);
    glDeleteTextures(1, &shadow_texture);
    for (GLuint p : {lit, depth, line}) glDeleteProgram(p);
  }

  // The passes of Renderer::draw, in order.
  void upload_surfaces(const RenderScene& scene);
  void shadow_pass(const RenderScene& scene, const Frame& f);
  void lit_uniforms(const RenderCamera& camera, const RenderSettings& look, const Frame& f,
                    bool shadows);
  void lit_pass(const RenderScene& scene, const std::vector<GroundQuad>& grounds, const Frame& f);
  void line_pass(const RenderScene& scene, const DrawOptions& options, const Frame& f);

  // Uniforms of the lit program (lit_uniforms makes it current).
  GLint uniform(const char* name) const { return glGetUniformLocation(lit, name); }
  void vec3(const char* name, const Vec3& v) const {
    glUniform3f(uniform(name), float(v.x()), float(v.y()), float(v.z()));
  }
};

// The surfaces, uploaded once for both passes.
void Renderer::Impl::upload_surfaces(const RenderScene& scene) {
  if (!scene.cloth.triangles.empty()) cloth.upload(scene.cloth);
  while (solids.size() < scene.solids.size()) solids.emplace_back().create();
  for (std::size_t k = 0; k < scene.solids.size(); ++k) solids[k].upload(scene.solids[k]);
}

void Renderer::Impl::shadow_pass(const RenderScene& scene, const Frame& f) {
  glBindFramebuffer(GL_FRAMEBUFFER, shadow_fbo);
  glViewport(0, 0, kShadowSize, kShadowSize);
  glClear(GL_DEPTH_BUFFER_BIT);
  glEnable(GL_DEPTH_TEST);
  glDisable(GL_CULL_FACE);
  glUseProgram(depth);
  glUniformMatrix4fv(glGetUniformLocation(depth, "u_light_matrix"), 1, GL_FALSE,
                     f.light_matrix.data());
  if (!scene.cloth.triangles.empty()) cloth.draw_triangles();
  for (std::size_t k = 0; k < scene.solids.size(); ++k) solids[k].draw_triangles();
}

void Renderer::Impl::lit_uniforms(const RenderCamera& camera, const RenderSettings& look,
                                  const Frame& f, bool shadows) {
  glUseProgram(lit);
  glUniformMatrix4fv(uniform("u_view_projection"), 1, GL_FALSE, f.view_projection.data());
  glUniformMatrix4fv(uniform("u_light_matrix"), 1, GL_FALSE, f.light_matrix.data());
  vec3("u_eye", camera.eye);
  vec3("u_light_dir", f.light_dir);
  vec3("u_up", f.up);
  vec3("u_front", look.front);
  vec3("u_back", look.back);
  vec3("u_solid", Vec3(0.55, 0.60, 0.68));
  vec3("u_background", look.background);
  glUniform1i(uniform("u_shadows"), shadows ? 1 : 0);
  glActiveTexture(GL_TEXTURE0);
  glBindTexture(GL_TEXTURE_2D, shadow_texture);
  glUniform1i(uniform("u_shadow_map"), 0);
}

void Renderer::Impl::lit_pass(const RenderScene& scene, const std::vector<GroundQuad>& grounds,
                              const Frame& f) {
  // Ground first, pushed back a little so that cloth lying on it wins the depth test.
  glEnable(GL_POLYGON_OFFSET_FILL);
  glPolygonOffset(1.0f, 4.0f);
  for (const GroundQuad& g : grounds) {
    glUniform1i(uniform("u_mode"), 3);
    vec3("u_grid_u", g.u);
    vec3("u_grid_v", g.v);
    vec3("u_grid_origin", g.origin);
    vec3("u_grid_centre", g.centre);
    glUniform1f(uniform("u_grid_spacing"), float(f.grid_spacing));
    glUniform1f(uniform("u_fade"), float(f.ground_half));
    ground.upload(g.positions, g.normals, {}, &g.triangles);
    ground.draw_triangles();
  }
  glPolygonOffset(1.0f, 1.0f);  // surfaces behind the wireframe and the springs
  glUniform1i(uniform("u_mode"), 2);
  for (std::size_t k = 0; k < scene.solids.size(); ++k) solids[k].draw_triangles();
  if (!scene.cloth.triangles.empty()) {
    glUniform1i(uniform("u_mode"), scene.cloth.colors.empty() ? 0 : 1);
    cloth.draw_triangles();
  }
  glDisable(GL_POLYGON_OFFSET_FILL);
}

// Lines and dots: the wireframe, springs and pins.
void Renderer::Impl::line_pass(const RenderScene& scene, const DrawOptions& options,
                               const Frame& f) {
  glUseProgram(line);
  glUniformMatrix4fv(glGetUniformLocation(line, "u_view_projection"), 1, GL_FALSE,
                     f.view_projection.data());
  if (options.wireframe && !scene.cloth.triangles.empty()) {
    glBindVertexArray(cloth.vao);
    glDisableVertexAttribArray(2);
    glVertexAttrib3f(2, 0.12f, 0.10f, 0.10f);
    glPolygonMode(GL_FRONT_AND_BACK, GL_LINE);
    glDrawElements(GL_TRIANGLES, cloth.count, GL_UNSIGNED_INT, nullptr);
    glPolygonMode(GL_FRONT_AND_BACK, GL_FILL);
  }
  if (!scene.lines.empty()) {
    lines.upload(scene.lines, {}, scene.line_colors, nullptr);
    glDrawArrays(GL_LINES, 0, lines.count);
  }
  if (!scene.points.empty()) {
    glEnable(GL_PROGRAM_POINT_SIZE);
    glUniform1f(glGetUniformLocation(line, "u_point_size"), 7.0f);
    points.upload(scene.points, {}, {}, nullptr);
    glDisableVertexAttribArray(2);
    glVertexAttrib3f(2, 0.10f, 0.25f, 0.95f);
    glDisable(GL_DEPTH_TEST);  // pins show through the cloth
    glDrawArrays(GL_POINTS, 0, points.count);
    glEnable(GL_DEPTH_TEST);
  }
  glBindVertexArray(0);
  glUseProgram(0);
}

Renderer::Renderer() : impl_(std::make_unique<Impl>()) {}
Renderer::~Renderer() = default;

void Renderer::draw(const RenderScene& scene, const RenderCamera& camera,
                    const RenderSettings& look, const DrawOptions& options, int width, int height,
                    int x0) {
  Impl& r = *impl_;
  GLint target_fbo = 0;
  glGetIntegerv(GL_DRAW_FRAMEBUFFER_BINDING, &target_fbo);
  const Frame f = frame_for(scene, camera, width, height);
  const std::vector<GroundQuad> grounds = ground_quads(scene, f);
  r.upload_surfaces(scene);
  const bool shadows = options.shadows && look.shadows;
  if (shadows) r.shadow_pass(scene, f);

  glBindFramebuffer(GL_FRAMEBUFFER, GLuint(target_fbo));
  glViewport(x0, 0, width, height);
  const Vec3& bg = look.background;
  glClearColor(float(bg.x()), float(bg.y()), float(bg.z()), 1.0f);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  glEnable(GL_DEPTH_TEST);
  glDisable(GL_CULL_FACE);
  r.lit_uniforms(camera, look, f, shadows);
  r.lit_pass(scene, grounds, f);
  r.line_pass(scene, options, f);
}

}  // namespace drape
