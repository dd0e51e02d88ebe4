// The model bake: grid (grid.cpp) or mesh -> particles, lumped masses, springs with physical
// stiffness.
//
// Stiffness mapping. A spring stands for a strip of fabric of width w (its share of the sheet
// across it) and rest length l. A membrane of stretch modulus S (N/m: force per unit width per
// unit strain) pulls on that strip with F = S w (dL / l), so the spring constant is k = S w / l.
// On a square grid k = S whatever the spacing, which keeps the sheet's behaviour when the grid
// is refined; springs on the border rows or columns carry half a strip. Shear is carried by the
// cell diagonals. Under a shear gamma (engineering strain) the diagonal of a dx x dy cell, of
// length l, stretches by +-gamma dx dy / l, so two crossed diagonals of k = G l^2 / (2 dx dy)
// store 1/2 G gamma^2 dx dy: the energy of a membrane of shear modulus G over the cell. With
// `diagonals = "shared"` a cell keeps only the diagonal its two triangles share, alternating
// from cell to cell (the checkerboard of grid.cpp), with k = G l^2 / (dx dy). (A diagonal also
// stretches by (e_u dx^2 + e_v dy^2) / l under the normal strains; the cross term with gamma
// has opposite signs on the two diagonal directions and cancels over a pair of cells.) Crossed
// diagonals resist folding a cell along the triangles' shared edge, which shortens the other
// diagonal by l (1 - cos(theta / 2)) at a fold angle theta: a spurious bending stiffness of
// order G h^2 that locks coarse grids (it raised the Cusick drape coefficient of cotton
// shirting from 0.59 to 0.73 at 1 cm). The lab's drape test uses shared diagonals.
// Damping uses the same share: c = eta w / l for a viscous modulus eta (N*s/m). Warp (u) and
// weft (v) moduli may differ: grid rows take the warp's, columns the weft's, and a mesh edge at
// angle phi from u takes S_warp cos^2 phi + S_weft sin^2 phi.
//
// Bending ("dihedral", the default) has a true rigidity B (N*m). On a grid, each row and column
// is a chain of angle springs (angle_spring.h) with k = B w / h, which store 1/2 B w h kappa^2
// for a curvature kappa along the row: the energy of the strip of width w and length h they
// stand for. The twist that rows and columns do not see is carried by a dihedral hinge across
// each cell diagonal (hinges.cpp). A mesh cloth has a dihedral hinge on every interior edge.
// ("springs" keeps the report's skip-one springs, which have no linear rigidity.)
#include <drape/error.h>
#include <drape/model.h>
#include <drape/state.h>

#include "io/assets.h"
#include "io/obj_reader.h"
#include "model/bake.h"
#include "model/hinges.h"
#include "model/selectors.h"

#include <fmt/format.h>
#include <algorithm>
#include <cmath>
#include <map>

namespace drape {

namespace detail {

void add_spring(Model& m, std::int32_t a, std::int32_t b, double share, SpringKind kind,
                double modulus, double viscosity) {
  const double dx = m.rest_x[a] - m.rest_x[b], dy = m.rest_y[a] - m.rest_y[b],
               dz = m.rest_z[a] - m.rest_z[b];
  Springs& s = m.springs;
  s.a.push_back(a);
  s.b.push_back(b);
  s.rest.push_back(std::sqrt(dx * dx + dy * dy + dz * dz));
  s.stiffness.push_back(modulus * share);
  s.damping.push_back(viscosity * share);
  s.kind.push_back(kind);
}

void resize_particles(Model& m, std::size_t n) {
  m.particle_count = n;
  for (auto* v : {&m.rest_x, &m.rest_y, &m.rest_z, &m.mass, &m.area, &m.u, &m.v}) v->assign(n, 0.0);
}

}  // namespace detail

namespace {

void build_mesh(const Settings& s, Model& m) {
  const ClothSettings& c = s.cloth;
  const MaterialSettings& mat = s.material;
  const detail::TriangleMesh mesh = detail::read_obj_asset(s.base_dir, c.mesh, s.source);
  const std::size_t n = mesh.positions.size();
  detail::resize_particles(m, n);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 p = c.center + c.mesh_scale * mesh.positions[i];
    m.rest_x[i] = p.x();
    m.rest_y[i] = p.y();
    m.rest_z[i] = p.z();
    m.u[i] = mesh.u[i];
    m.v[i] = mesh.v[i];
  }
  m.triangles = mesh.triangles;
  const std::size_t tri_count = m.triangles.size() / 3;
  // edge (low, high) -> {adjacent triangle area sum, opposite vertices, triangle slots}
  struct EdgeInfo {
    double area = 0.0;
    std::vector<std::int32_t> opposite;
    std::vector<std::size_t> slots;
  };
  std::map<std::pair<std::int32_t, std::int32_t>, EdgeInfo> edges;
  auto pos = [&m](std::int32_t k) { return Vec3(m.rest_x[k], m.rest_y[k], m.rest_z[k]); };
  for (std::size_t t = 0; t < tri_count; ++t) {
    const std::int32_t* v = &m.triangles[3 * t];
    const double area = 0.5 * (pos(v[1]) - pos(v[0])).cross(pos(v[2]) - pos(v[0])).norm();
    if (!(area > 1e-14))
      throw Error(ErrorKind::kInput,
                  fmt::format("{}: triangle {} (vertices {}, {}, {}) has zero area", c.mesh, t,
                              v[0] + 1, v[1] + 1, v[2] + 1));
    for (int e = 0; e < 3; ++e) {
      m.area[v[e]] += area / 3.0;
      const std::int32_t a = v[e], b = v[(e + 1) % 3];
      EdgeInfo& info = edges[{std::min(a, b), std::max(a, b)}];
      info.area += area;
      info.opposite.push_back(v[(e + 2) % 3]);
      info.slots.push_back(3 * t + std::size_t(e));
    }
  }
  for (std::size_t i = 0; i < n; ++i)
    if (m.area[i] == 0.0)
      throw Error(ErrorKind::kInput,
                  fmt::format("{}: vertex {} is not used by any triangle", c.mesh, i + 1));
  m.triangle_springs.assign(m.triangles.size(), -1);
  for (const auto& [edge, info] : edges) {
    const double l = (pos(edge.first) - pos(edge.second)).norm();
    for (std::size_t slot : info.slots) m.triangle_springs[slot] = std::int32_t(m.springs.size());
    // k = S w / l with the strip width w = (adjacent area) / l.
    const Vec3 along = (pos(edge.first) - pos(edge.second)) / l;
    const double cos2 = std::pow(along.dot(c.u_axis), 2);
    detail::add_spring(m, edge.first, edge.second, info.area / (l * l), SpringKind::kStructural,
                       mat.stretch_warp * cos2 + mat.stretch_weft * (1.0 - cos2), mat.damping);
  }
  if (mat.bending == BendingModel::kDihedral) {
    detail::build_hinges(m, mat, c.u_axis, [](std::int32_t, std::int32_t) { return 1.0; });
    return;
  }
  // Bending springs across each interior edge, between the two opposite vertices.
  for (const auto& [edge, info] : edges) {
    if (info.opposite.size() != 2) continue;
    const double across = (pos(info.opposite[0]) - pos(info.opposite[1])).norm();
    if (across < 1e-12) continue;
    const double edge_length = (pos(edge.first) - pos(edge.second)).norm();
    detail::add_spring(m, info.opposite[0], info.opposite[1], edge_length / across,
                       SpringKind::kBending, mat.bend_spring, mat.damping);
  }
}

// A bending element half inside a clamp (one of its segments or triangles held still) bends
// only over its free half: the curvature it stands for is spread over half the length (angle
// spring) or over the free triangle's share (hinge), so its stiffness doubles, or scales by
// (A1 + A2) / A_free. Without this, a clamped strip's deflection is a left Riemann sum of the
// beam integral and sags too much by 2h/L (5% at 40 segments); with it, the trapezoidal rule,
// O(h^2). Where a pin's region (a ball or box) ends between the held particle b and the free one
// next to it, at a fraction t of that segment from b, the angle spring at b stands for the dual
// length l (from -l/2 to l/2 about b) of which l/2 - t l is free: its factor is 1 / (1/2 - t),
// at most kStiffest (nearly rigid as t nears 1/2); for t > 1/2 the clamp also reaches into the free
// particle's own dual length, which keeps 3/2 - t of it. So a clamp bends at its region's edge,
// not at the grid's staircase of held particles inside it (the Cusick disk: the outermost held
// particles lie up to a cell inside the disk's rim). The factor of angle spring k for the held
// particles `held` (1 when not clamped):
constexpr double kStiffest = 64.0;

// The fraction t in [0, 1) of the segment from held particle b to free particle o at which
// b's pin region ends (0 when b is held by no region: the clamp edge at b), by bisection.
double clamp_edge(const Model& m, std::int32_t b, std::int32_t o) {
  const Vec3 xb(m.rest_x[b], m.rest_y[b], m.rest_z[b]), xo(m.rest_x[o], m.rest_y[o], m.rest_z[o]);
  for (const ClampRegion& region : m.clamp_regions) {
    detail::Selection s;
    s.region = region.ball ? detail::Selection::Region::kBall : detail::Selection::Region::kBox;
    std::copy(std::begin(region.values), std::end(region.values), s.values);
    auto inside = [&s](const Vec3& p) { return s.contains(p.x(), p.y(), p.z()); };
    if (!inside(xb) || inside(xo)) continue;
    double lo = 0.0, hi = 1.0;
    for (int it = 0; it < 30; ++it) {
      const double mid = 0.5 * (lo + hi);
      (inside(xb + mid * (xo - xb)) ? lo : hi) = mid;
    }
    return lo;
  }
  return 0.0;
}

double angle_clamp(const Model& m, const std::vector<std::uint8_t>& held, std::size_t k) {
  const std::int32_t a = m.angles.a[k], b = m.angles.b[k], c = m.angles.c[k];
  const bool first = held[a] && held[b];
  const bool second = held[b] && held[c];
  if (first != second)
    return 1.0 / std::max(0.5 - clamp_edge(m, b, first ? c : a), 1.0 / kStiffest);
  if (!held[b] && held[a] != held[c]) {
    const double t = clamp_edge(m, held[a] ? a : c, b);
    if (t > 0.5) return 1.0 / (1.5 - t);
  }
  return 1.0;
}

// The same for hinge k.
double hinge_clamp(const Model& m, const std::vector<std::uint8_t>& held, std::size_t k) {
  const Hinges& h = m.hinges;
  const bool edge = held[h.a[k]] && held[h.b[k]];
  const bool first = edge && held[h.c[k]], second = edge && held[h.d[k]];
  if (first == second) return 1.0;
  auto pos = [&m](std::int32_t i) { return Vec3(m.rest_x[i], m.rest_y[i], m.rest_z[i]); };
  const double a1 = (pos(h.c[k]) - pos(h.a[k])).cross(pos(h.c[k]) - pos(h.b[k])).norm();
  const double a2 = (pos(h.d[k]) - pos(h.b[k])).cross(pos(h.d[k]) - pos(h.a[k])).norm();
  return (a1 + a2) / (first ? a2 : a1);
}

std::vector<std::uint8_t> held_flags(std::size_t n, std::span<const std::int32_t> held) {
  std::vector<std::uint8_t> flags(n, 0);
  for (std::int32_t p : held) flags[std::size_t(p)] = 1;
  return flags;
}

// stiffness / f_was * f_now, written so that a first bake (f_was = 1) is one product.
void rescale(double& stiffness, double f_was, double f_now) {
  if (f_was == f_now) return;
  if (f_was != 1.0) stiffness /= f_was;
  if (f_now != 1.0) stiffness *= f_now;
}

}  // namespace

std::vector<std::int32_t> select_particles(const Model& model, const std::string& selector,
                                           const std::string& where) {
  const bool masked = !model.grid_index.empty();
  const std::size_t count =
      masked ? std::size_t(model.grid_nu) * std::size_t(model.grid_nv) : model.particle_count;
  detail::Selection s = detail::resolve_selector(selector, model.grid_nu, model.grid_nv, count);
  if (!s.error.empty()) throw Error(ErrorKind::kInput, fmt::format("{}: {}", where, s.error));
  if (masked && s.region == detail::Selection::Region::kNone) {
    // Grid positions -> the particles of a shaped grid (positions off the cloth drop out).
    std::vector<std::int32_t> of_grid(count, -1);
    for (std::size_t i = 0; i < model.particle_count; ++i)
      of_grid[std::size_t(model.grid_index[i])] = std::int32_t(i);
    std::vector<std::int32_t> kept;
    for (std::int32_t g : s.particles)
      if (of_grid[std::size_t(g)] >= 0) kept.push_back(of_grid[std::size_t(g)]);
    if (kept.empty())
      throw Error(ErrorKind::kInput,
                  fmt::format("{}: '{}' selects no particle of this {} cloth (its grid positions "
                              "lie outside the shape)",
                              where, selector, "shaped"));
    s.particles = std::move(kept);
  }
  if (s.region != detail::Selection::Region::kNone) {
    for (std::size_t i = 0; i < model.particle_count; ++i)
      if (s.contains(model.rest_x[i], model.rest_y[i], model.rest_z[i]))
        s.particles.push_back(std::int32_t(i));
    if (s.particles.empty())
      throw Error(ErrorKind::kInput,
                  fmt::format("{}: '{}' contains no particle of the cloth", where, selector));
  }
  return std::move(s.particles);
}

void rebake_clamps(Model& m, std::span<const std::int32_t> was, std::span<const std::int32_t> now) {
  const std::vector<std::uint8_t> held_was = held_flags(m.particle_count, was);
  const std::vector<std::uint8_t> held_now = held_flags(m.particle_count, now);
  for (std::size_t k = 0; k < m.angles.size(); ++k)
    rescale(m.angles.stiffness[k], angle_clamp(m, held_was, k), angle_clamp(m, held_now, k));
  for (std::size_t k = 0; k < m.hinges.size(); ++k)
    rescale(m.hinges.stiffness[k], hinge_clamp(m, held_was, k), hinge_clamp(m, held_now, k));
}

Model build_model(const Settings& s, Kinematics* kinematics) {
  Model m;
  if (s.cloth.is_grid())
    detail::build_grid(s, m);
  else
    build_mesh(s, m);
  m.total_mass = 0.0;
  for (std::size_t i = 0; i < m.particle_count; ++i) {
    m.mass[i] = s.material.density * m.area[i];
    m.total_mass += m.mass[i];
  }
  for (const PinSettings& pin : s.pins)
    for (const std::string& selector : pin.select) {
      const detail::Selection region = detail::resolve_selector(selector, 0, 0, 0);
      if (region.region == detail::Selection::Region::kNone) continue;
      ClampRegion r;
      r.ball = region.region == detail::Selection::Region::kBall;
      std::copy(std::begin(region.values), std::end(region.values), r.values);
      m.clamp_regions.push_back(r);
    }
  Kinematics scene = build_kinematics(s, m);
  rebake_clamps(m, {}, scene.pinned);
  if (kinematics) *kinematics = std::move(scene);
  return m;
}

State State::from_model(const Model& m) {
  State s;
  s.x = m.rest_x;
  s.y = m.rest_y;
  s.z = m.rest_z;
  s.vx.assign(m.particle_count, 0.0);
  s.vy.assign(m.particle_count, 0.0);
  s.vz.assign(m.particle_count, 0.0);
  s.inv_mass.resize(m.particle_count);
  for (std::size_t i = 0; i < m.particle_count; ++i) s.inv_mass[i] = 1.0 / m.mass[i];
  s.broken.assign(m.springs.size(), 0);
  s.stiffness = m.springs.stiffness;
  s.damping = m.springs.damping;
  return s;
}

}  // namespace drape
