// What a picture shows: the cloth, the colliders tessellated at the picture's time, and the
// camera that frames them. No OpenGL here.
#include <drape/collider_meshes.h>
#include <drape/output.h>
#include <drape/render.h>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace drape {

namespace {

void push(std::vector<float>& v, const Vec3& p) {
  v.push_back(float(p.x()));
  v.push_back(float(p.y()));
  v.push_back(float(p.z()));
}

// Blue (no strain) through green and yellow to red (at scale and beyond).
Vec3 strain_color(double strain, double scale) {
  const double t = std::clamp(strain / scale, 0.0, 1.0);
  static const Vec3 stops[4] = {
      {0.15, 0.30, 0.85}, {0.15, 0.75, 0.35}, {0.95, 0.85, 0.15}, {0.90, 0.10, 0.10}};
  const double x = 3.0 * t;
  const int k = std::min(2, int(x));
  return stops[k] + (x - k) * (stops[k + 1] - stops[k]);
}

}  // namespace

void compute_normals(RenderMesh& m) {
  const std::size_t n = m.positions.size() / 3;
  std::vector<double> acc(3 * n, 0.0);
  const auto at = [&m](std::int32_t i) {
    return Vec3(m.positions[3 * std::size_t(i)], m.positions[3 * std::size_t(i) + 1],
                m.positions[3 * std::size_t(i) + 2]);
  };
  for (std::size_t t = 0; t + 2 < m.triangles.size(); t += 3) {
    const std::int32_t a = m.triangles[t], b = m.triangles[t + 1], c = m.triangles[t + 2];
    const Vec3 cross = (at(b) - at(a)).cross(at(c) - at(a));  // length: twice the area
    for (std::int32_t v : {a, b, c})
      for (int k = 0; k < 3; ++k) acc[3 * std::size_t(v) + std::size_t(k)] += cross[k];
  }
  m.normals.assign(3 * n, 0.0f);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 v(acc[3 * i], acc[3 * i + 1], acc[3 * i + 2]);
    const Vec3 u = v.norm() > 0.0 ? Vec3(v.normalized()) : Vec3::UnitY();
    for (int k = 0; k < 3; ++k) m.normals[3 * i + std::size_t(k)] = float(u[k]);
  }
}

struct ColliderGeometry::Impl {
  ColliderMeshes meshes;
  mutable std::vector<ColliderMesh> solids;  // the last pose's, reused
  mutable std::vector<ColliderPlane> planes;

  explicit Impl(const Settings& s) : meshes(s) {}
};

ColliderGeometry::ColliderGeometry(const Settings& settings)
    : impl_(std::make_unique<Impl>(settings)) {}
ColliderGeometry::~ColliderGeometry() = default;

void ColliderGeometry::add_to(RenderScene& scene, double t) const {
  impl_->meshes.pose(t, impl_->solids, impl_->planes);
  for (const ColliderPlane& p : impl_->planes) scene.planes.push_back({p.point, p.normal});
  for (ColliderMesh& m : impl_->solids) {
    RenderMesh& r = scene.solids.emplace_back();
    r.positions = std::move(m.positions);
    r.normals = std::move(m.normals);
    r.triangles = std::move(m.triangles);
  }
  update_bounds(scene);
}

void add_colliders(RenderScene& scene, const Settings& settings, double t) {
  ColliderGeometry(settings).add_to(scene, t);
}

void set_cloth(RenderScene& scene, const Simulation& sim, const DrawOptions& options) {
  const Model& model = sim.model();
  const State& s = sim.state();
  const std::size_t n = model.particle_count;
  RenderMesh& m = scene.cloth;
  m.positions.resize(3 * n);
  for (std::size_t i = 0; i < n; ++i) {
    m.positions[3 * i] = float(s.x[i]);
    m.positions[3 * i + 1] = float(s.y[i]);
    m.positions[3 * i + 2] = float(s.z[i]);
  }
  m.triangles.clear();
  for (std::size_t t = 0; t < model.triangles.size() / 3; ++t)
    if (triangle_intact(model, s, t))
      m.triangles.insert(m.triangles.end(), model.triangles.begin() + std::ptrdiff_t(3 * t),
                         model.triangles.begin() + std::ptrdiff_t(3 * t + 3));
  compute_normals(m);

  const Springs& sp = model.springs;
  const auto strain_of = [&](std::size_t e) {
    const std::int32_t a = sp.a[e], b = sp.b[e];
    const double len = Vec3(s.x[a] - s.x[b], s.y[a] - s.y[b], s.z[a] - s.z[b]).norm();
    return (len - sp.rest[e]) / sp.rest[e];
  };
  m.colors.clear();
  if (options.strain) {
    // Each particle shows the largest strain of its structural springs; a particle next to a
    // broken spring shows the top of the scale.
    std::vector<double> worst(n, 0.0);
    for (std::size_t e = 0; e < sp.size(); ++e) {
      if (sp.kind[e] != SpringKind::kStructural) continue;
      const double strain = s.broken[e] ? 1e30 : strain_of(e);
      for (std::int32_t p : {sp.a[e], sp.b[e]})
        worst[std::size_t(p)] = std::max(worst[std::size_t(p)], strain);
    }
    m.colors.resize(3 * n);
    for (std::size_t i = 0; i < n; ++i) {
      const Vec3 c = strain_color(worst[i], options.strain_scale);
      for (int k = 0; k < 3; ++k) m.colors[3 * i + std::size_t(k)] = float(c[k]);
    }
  }
  scene.lines.clear();
  scene.line_colors.clear();
  if (options.springs)
    for (std::size_t e = 0; e < sp.size(); ++e) {
      if (s.broken[e]) continue;
      const double strain = strain_of(e);
      const Vec3 c = strain > options.strain_scale           ? Vec3(0.95, 0.1, 0.1)
                     : sp.kind[e] == SpringKind::kStructural ? Vec3(0.15, 0.15, 0.18)
                     : sp.kind[e] == SpringKind::kShear      ? Vec3(0.2, 0.35, 0.6)
                                                             : Vec3(0.3, 0.55, 0.3);
      for (std::int32_t p : {sp.a[e], sp.b[e]}) {
        push(scene.lines, Vec3(s.x[p], s.y[p], s.z[p]));
        push(scene.line_colors, c);
      }
    }
  scene.points.clear();
  if (options.pinned)
    for (std::int32_t p : sim.kinematics().pinned) push(scene.points, Vec3(s.x[p], s.y[p], s.z[p]));
  update_bounds(scene);
}

void set_cloth(RenderScene& scene, const std::vector<Vec3>& positions,
               const std::vector<std::int32_t>& triangles) {
  RenderMesh& m = scene.cloth;
  m.positions.clear();
  for (const Vec3& p : positions) push(m.positions, p);
  m.triangles = triangles;
  m.colors.clear();
  compute_normals(m);
  update_bounds(scene);
}

void update_bounds(RenderScene& scene) {
  Vec3 lo = Vec3::Constant(1e300), hi = Vec3::Constant(-1e300);
  const auto add = [&](const std::vector<float>& p) {
    for (std::size_t i = 0; i + 2 < p.size(); i += 3) {
      const Vec3 x(p[i], p[i + 1], p[i + 2]);
      if (!x.allFinite()) continue;
      lo = lo.cwiseMin(x);
      hi = hi.cwiseMax(x);
    }
  };
  add(scene.cloth.positions);
  for (const RenderMesh& m : scene.solids) add(m.positions);
  if (lo.x() > hi.x()) lo = hi = Vec3::Zero();
  scene.lo = lo;
  scene.hi = hi;
}

RenderCamera default_camera(const Settings& settings, const RenderScene& scene, double aspect) {
  RenderCamera cam;
  const Vec3 g = settings.simulation.gravity;
  cam.up = g.norm() > 0.0 ? Vec3(-g.normalized()) : Vec3::UnitY();
  cam.fov = settings.render.fov;
  const Vec3 centre = 0.5 * (scene.lo + scene.hi);
  const double radius = std::max(0.5 * (scene.hi - scene.lo).norm(), 0.05);
  cam.target = settings.render.target.value_or(centre);
  if (settings.render.eye) {
    cam.eye = *settings.render.eye;
  } else {
    // From the front (+z, or +x when up is along z), a little to the side and above.
    Vec3 front = Vec3::UnitZ() - Vec3::UnitZ().dot(cam.up) * cam.up;
    if (front.norm() < 0.3) front = Vec3::UnitX() - Vec3::UnitX().dot(cam.up) * cam.up;
    front.normalize();
    const Vec3 side = cam.up.cross(front);
    const Vec3 dir = (front + 0.55 * cam.up + 0.45 * side).normalized();
    const double half = 0.5 * cam.fov * std::numbers::pi / 180.0;
    const double fit = std::min(std::tan(half), std::tan(half) * aspect);  // the narrower way
    const double distance = 0.95 * radius / std::sin(std::atan(fit));
    cam.eye = cam.target + distance * dir;
  }
  // "up" must not be along the line of sight.
  const Vec3 view = (cam.target - cam.eye).normalized();
  if (std::abs(view.dot(cam.up)) > 0.999)
    cam.up = std::abs(view.z()) < 0.9 ? Vec3::UnitZ() : Vec3::UnitX();
  return cam;
}

namespace {

// Camera frame: right, true up, and forward (unit).
void camera_frame(const RenderCamera& cam, Vec3& right, Vec3& up, Vec3& forward) {
  forward = (cam.target - cam.eye).normalized();
  right = forward.cross(cam.up).normalized();
  up = right.cross(forward);
}

}  // namespace

bool project(const RenderCamera& cam, int width, int height, const Vec3& p, double& px,
             double& py) {
  Vec3 right, up, forward;
  camera_frame(cam, right, up, forward);
  const Vec3 d = p - cam.eye;
  const double z = d.dot(forward);
  if (z <= 0.0) return false;
  const double f = 1.0 / std::tan(0.5 * cam.fov * std::numbers::pi / 180.0);
  const double aspect = double(width) / double(height);
  const double ndc_x = f / aspect * d.dot(right) / z, ndc_y = f * d.dot(up) / z;
  px = 0.5 * (ndc_x + 1.0) * width;
  py = 0.5 * (1.0 - ndc_y) * height;
  return true;
}

Vec3 pixel_ray(const RenderCamera& cam, int width, int height, double px, double py) {
  Vec3 right, up, forward;
  camera_frame(cam, right, up, forward);
  const double f = 1.0 / std::tan(0.5 * cam.fov * std::numbers::pi / 180.0);
  const double aspect = double(width) / double(height);
  const double ndc_x = 2.0 * px / width - 1.0, ndc_y = 1.0 - 2.0 * py / height;
  return (forward + ndc_x * aspect / f * right + ndc_y / f * up).normalized();
}

}  // namespace drape
