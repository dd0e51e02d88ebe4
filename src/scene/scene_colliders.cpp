// The scene's [[collider]] tables: the shape (plane, sphere, capsule, box, closed mesh), its
// surface (friction, restitution, thickness) and its rigid motion, validated once.
#include <drape/error.h>
#include <drape/scene.h>

#include "collision/mesh_check.h"
#include "collision/sphere_fit.h"
#include "io/assets.h"
#include "io/obj_reader.h"
#include "scene/scene_sections.h"

#include <fmt/format.h>

namespace drape::detail {

namespace {

void read_collider_motion(TableReader& r, const toml::table& t, const std::string& section,
                          const std::string& source, ColliderMotion& m) {
  r.read("velocity", m.velocity);
  r.read("angular_velocity", m.angular_velocity);
  if (r.has("pivot")) {
    Vec3 pivot = Vec3::Zero();
    r.read("pivot", pivot);
    m.pivot = pivot;
  }
  r.read("start", m.start, Range::non_negative());
  if (r.has("end")) r.read("end", m.end, Range::non_negative());
  if (m.end <= m.start) r.fail("end", fmt::format("must be after start ({} s)", m.start));
  if (!r.has("keyframe")) return;
  if (r.has("velocity") || r.has("angular_velocity"))
    r.fail("keyframe", "give either keyframes or velocity/angular_velocity, not both");
  const auto keys = table_array(t, "keyframe", source);
  for (std::size_t k = 0; k < keys.size(); ++k) {
    TableReader kr(*keys[k], fmt::format("{}.keyframe[{}]", section, k), source);
    ColliderKeyframe key;
    if (!kr.has("time")) kr.fail("time", "missing; a keyframe has time (s), offset and rotation");
    kr.read("time", key.time, Range::non_negative());
    kr.read("offset", key.offset);
    kr.read("rotation", key.rotation);
    if (!m.keyframes.empty() && key.time <= m.keyframes.back().time)
      kr.fail("time",
              fmt::format("must be after the previous keyframe's ({} s)", m.keyframes.back().time));
    kr.finish();
    m.keyframes.push_back(key);
  }
}

// Friction, restitution and thickness: the keys every collider shape has.
void read_surface(TableReader& r, const Settings& s, ColliderSettings& c) {
  // The cloth's friction, unless the collider sets its own; static defaults to kinetic.
  c.friction = s.material.friction;
  r.read("friction", c.friction, Range::non_negative());
  c.static_friction = c.friction;
  r.read("static_friction", c.static_friction, Range::non_negative());
  if (c.static_friction < c.friction)
    r.fail("static_friction",
           fmt::format("must be at least the (kinetic) friction {}: it takes more force to "
                       "start sliding than to keep sliding",
                       c.friction));
  r.read("restitution", c.restitution, Range::closed(0.0, 1.0));
  r.read("thickness", c.thickness, Range::non_negative());
}

void read_plane(TableReader& r, const Settings&, ColliderSettings& c) {
  c.type = ColliderType::kPlane;
  r.read("point", c.point);
  r.read("normal", c.normal, true);
  c.normal.normalize();
}

void read_capsule(TableReader& r, const Settings&, ColliderSettings& c) {
  c.type = ColliderType::kCapsule;
  for (const char* key : {"from", "to", "radius"})
    if (!r.has(key)) r.fail(key, "missing; a capsule has from, to (m) and radius (m)");
  r.read("from", c.from);
  r.read("to", c.to);
  r.read("radius", c.radius, Range::positive());
}

void read_box(TableReader& r, const Settings&, ColliderSettings& c) {
  c.type = ColliderType::kBox;
  if (!r.has("size")) r.fail("size", "missing; a box has center, size (m) and rotation (deg)");
  r.read("center", c.center);
  r.read("size", c.size);
  if (c.size.minCoeff() <= 0.0) r.fail("size", "every extent must be > 0");
  r.read("rotation", c.rotation);
}

void read_mesh(TableReader& r, const Settings& s, ColliderSettings& c) {
  c.type = ColliderType::kMesh;
  r.read("mesh", c.mesh);
  if (c.mesh.empty()) r.fail("mesh", "missing; give the OBJ file of a closed triangle mesh");
  r.read("scale", c.scale, Range::positive());
  r.read("center", c.center);
  r.read("rotation", c.rotation);
  check_readable_asset(r, "mesh", c.mesh, s);
  try {
    const TriangleMesh mesh = read_obj_asset(s.base_dir, c.mesh, s.source);
    check_closed_mesh(mesh.positions, mesh.triangles, c.mesh);
  } catch (const Error& e) {
    r.fail("mesh", e.what());
  }
}

// A sphere from its centre and radius, or fitted by least squares to an OBJ mesh. The fit is
// the one value Settings derives: the colliders, the renderer and `drape info` read the same
// sphere, and a mesh that is no sphere is refused here, with its line.
void read_sphere(TableReader& r, const Settings& s, ColliderSettings& c) {
  c.type = ColliderType::kSphere;
  r.read("center", c.center);
  r.read("radius", c.radius, Range::positive());
  r.read("mesh", c.mesh);
  if (c.mesh.empty()) return;
  if (r.has("center") || r.has("radius"))
    r.fail("mesh", "give either `mesh` or `center` and `radius`, not both");
  check_readable_asset(r, "mesh", c.mesh, s);
  const std::string who = c.mesh;
  const TriangleMesh mesh = read_obj_asset(s.base_dir, c.mesh, s.source);
  SphereFit fit;
  if (!fit_sphere(mesh.positions, fit))
    r.fail("mesh",
           fmt::format("'{}' does not define a sphere (too few or coplanar vertices)", who));
  if (fit.rms_error > 0.05 * fit.radius)
    r.fail("mesh",
           fmt::format("'{}' is not close to a sphere (RMS error {:.3g} m for radius {:.3g} m)",
                       who, fit.rms_error, fit.radius));
  c.center = fit.center;
  c.radius = fit.radius;
}

std::string vec3_text(const Vec3& v) {
  return fmt::format("({:.4g}, {:.4g}, {:.4g})", v.x(), v.y(), v.z());
}

std::string describe_plane(const ColliderSettings& c) {
  return fmt::format("plane through {} normal {}", vec3_text(c.point), vec3_text(c.normal));
}

std::string describe_sphere(const ColliderSettings& c) {
  return fmt::format("sphere centre {} radius {:.4g} m{}", vec3_text(c.center), c.radius,
                     c.mesh.empty() ? "" : fmt::format(" (fitted to {})", c.mesh));
}

std::string describe_capsule(const ColliderSettings& c) {
  return fmt::format("capsule {} to {} radius {:.4g} m", vec3_text(c.from), vec3_text(c.to),
                     c.radius);
}

std::string describe_box(const ColliderSettings& c) {
  return fmt::format("box centre {} size {} rotation {} deg", vec3_text(c.center),
                     vec3_text(c.size), vec3_text(c.rotation));
}

std::string describe_mesh(const ColliderSettings& c) {
  return fmt::format("mesh {} x {} at {} rotation {} deg", c.mesh, c.scale, vec3_text(c.center),
                     vec3_text(c.rotation));
}

// Each shape's keys: its `type`, the reader of its table and its one-line description. The
// shape itself is a file of src/collision/ (its line in collision/shapes.cpp).
struct ShapeKeys {
  const char* type;
  ColliderType kind;
  void (*read)(TableReader& r, const Settings& s, ColliderSettings& c);
  std::string (*describe)(const ColliderSettings& c);
};

const ShapeKeys kShapeKeys[] = {
    {"plane", ColliderType::kPlane, read_plane, describe_plane},
    {"sphere", ColliderType::kSphere, read_sphere, describe_sphere},
    {"capsule", ColliderType::kCapsule, read_capsule, describe_capsule},
    {"box", ColliderType::kBox, read_box, describe_box},
    {"mesh", ColliderType::kMesh, read_mesh, describe_mesh},
};

}  // namespace

ColliderSettings read_collider(const toml::table& t, const std::string& section,
                               const Settings& s) {
  ColliderSettings c;
  TableReader r(t, section, s.source);
  std::vector<std::string> types;
  std::string listed;  // "\"plane\", \"sphere\", ... or \"mesh\""
  for (const ShapeKeys& k : kShapeKeys) {
    types.emplace_back(k.type);
    const bool last = &k == &kShapeKeys[std::size(kShapeKeys) - 1];
    listed += fmt::format("{}\"{}\"", types.size() == 1 ? "" : last ? " or " : ", ", k.type);
  }
  std::string type;
  r.read("type", type, types);
  if (type.empty()) r.fail("type", fmt::format("missing; give type = {}", listed));
  read_surface(r, s, c);
  for (const ShapeKeys& k : kShapeKeys)
    if (type == k.type) k.read(r, s, c);
  read_collider_motion(r, t, section, s.source, c.motion);
  r.finish();
  return c;
}

}  // namespace drape::detail

namespace drape {

std::string collider_summary(const ColliderSettings& c) {
  for (const detail::ShapeKeys& k : detail::kShapeKeys)
    if (k.kind == c.type) return k.describe(c);
  return "collider";
}

}  // namespace drape
