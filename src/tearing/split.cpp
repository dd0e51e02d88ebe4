#include "tearing/split.h"

#include <algorithm>
#include <map>
#include <numeric>
#include <queue>

namespace drape::detail {

namespace {

// Union-find over 0..n-1 with the smaller index as the root, so groups come out in a fixed order.
struct Groups {
  std::vector<std::int32_t> parent;
  explicit Groups(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  std::int32_t find(std::int32_t i) {
    while (parent[std::size_t(i)] != i) {
      parent[std::size_t(i)] = parent[std::size_t(parent[std::size_t(i)])];  // path halving
      i = parent[std::size_t(i)];
    }
    return i;
  }
  void join(std::int32_t a, std::int32_t b) {
    a = find(a), b = find(b);
    if (a != b) parent[std::size_t(std::max(a, b))] = std::min(a, b);
  }
};

double segment_distance(const Vec3& p, const Vec3& a, const Vec3& b) {
  const Vec3 d = b - a;
  const double t = std::clamp((p - a).dot(d) / d.squaredNorm(), 0.0, 1.0);
  return (p - (a + t * d)).norm();
}

// The edge slots of the given triangles whose spring is `from` now name `to`.
void retarget_slots(Model& m, const std::vector<std::int32_t>& triangles, std::int32_t from,
                    std::int32_t to) {
  for (std::int32_t t : triangles)
    for (int e = 0; e < 3; ++e) {
      std::int32_t& slot_spring = m.triangle_springs[3 * std::size_t(t) + std::size_t(e)];
      if (slot_spring == from) slot_spring = to;
    }
}

}  // namespace

Splitter::Splitter(const Model& m) {
  const std::size_t slots = m.triangles.size(), tris = slots / 3;
  twin_.assign(slots, -1);
  cut_.assign(slots, 0);
  std::map<std::pair<std::int32_t, std::int32_t>, std::vector<std::int32_t>> edges;
  for (std::size_t s = 0; s < slots; ++s) {
    const std::int32_t a = m.triangles[s], b = m.triangles[next_slot(s)];
    edges[{std::min(a, b), std::max(a, b)}].push_back(std::int32_t(s));
  }
  for (const auto& [key, list] : edges)
    if (list.size() == 2) {  // a border edge has one slot; a non-manifold one, more: no twin
      twin_[std::size_t(list[0])] = list[1];
      twin_[std::size_t(list[1])] = list[0];
    }
  area_.resize(tris);
  auto rest = [&m](std::int32_t i) { return Vec3(m.rest_x[i], m.rest_y[i], m.rest_z[i]); };
  for (std::size_t t = 0; t < tris; ++t) {
    const std::int32_t* v = &m.triangles[3 * t];
    area_[t] = 0.5 * (rest(v[1]) - rest(v[0])).cross(rest(v[2]) - rest(v[0])).norm();
  }
  origin_.resize(m.particle_count);
  std::iota(origin_.begin(), origin_.end(), 0);
  fan_.assign(m.particle_count, {});
  for (std::size_t t = 0; t < tris; ++t)
    for (int j = 0; j < 3; ++j)
      fan_[std::size_t(m.triangles[3 * t + j])].push_back(std::int32_t(t));
  border_.assign(m.particle_count, 0);
  for (std::size_t slot = 0; slot < slots; ++slot)
    if (twin_[slot] < 0)
      border_[std::size_t(m.triangles[slot])] = border_[std::size_t(m.triangles[next_slot(slot)])] =
          1;
  split_.assign(m.particle_count, 0);
  touched_.assign(m.particle_count, 0);
  users_.assign(tris, {});
  const std::size_t counts[3] = {m.springs.size(), m.angles.size(), m.hinges.size()};
  std::vector<std::int32_t> support;
  for (Kind kind : {Kind::kSpring, Kind::kAngleSpring, Kind::kHinge})
    for (std::size_t k = 0; k < counts[std::size_t(kind)]; ++k) {
      support_of(m, {kind, std::int32_t(k)}, support);
      add_support({kind, std::int32_t(k)}, support);
    }
}

std::int32_t* Splitter::particles(Model& m, Ref r, int j) {
  const auto k = std::size_t(r.index);
  if (r.kind == Kind::kSpring) return j == 0 ? &m.springs.a[k] : &m.springs.b[k];
  if (r.kind == Kind::kAngleSpring)
    return j == 0 ? &m.angles.a[k] : j == 1 ? &m.angles.b[k] : &m.angles.c[k];
  return j == 0   ? &m.hinges.a[k]
         : j == 1 ? &m.hinges.b[k]
         : j == 2 ? &m.hinges.c[k]
                  : &m.hinges.d[k];
}

std::int32_t Splitter::particle(const Model& m, Ref r, int j) {
  const auto k = std::size_t(r.index);
  if (r.kind == Kind::kSpring) return j == 0 ? m.springs.a[k] : m.springs.b[k];
  if (r.kind == Kind::kAngleSpring)
    return j == 0 ? m.angles.a[k] : j == 1 ? m.angles.b[k] : m.angles.c[k];
  return j == 0 ? m.hinges.a[k] : j == 1 ? m.hinges.b[k] : j == 2 ? m.hinges.c[k] : m.hinges.d[k];
}

void Splitter::support_of(const Model& m, Ref r, std::vector<std::int32_t>& out) const {
  const int n = arity(r.kind);
  std::int32_t p[4];
  for (int j = 0; j < n; ++j) p[j] = particle(m, r, j);
  auto holds = [&m](std::size_t t, std::int32_t q) {
    return m.triangles[3 * t] == q || m.triangles[3 * t + 1] == q || m.triangles[3 * t + 2] == q;
  };
  out.clear();
  for (int j = 0; j < n; ++j)
    for (std::int32_t t : fan_[std::size_t(p[j])]) {
      int count = 0;
      for (int i = 0; i < n; ++i) count += holds(std::size_t(t), p[i]);
      if (count >= 2) out.push_back(t);
    }
  if (out.empty() && n == 2)  // ends in neighbouring triangles (a cell's other diagonal)
    for (std::int32_t t : fan_[std::size_t(p[0])])
      for (int e = 0; e < 3; ++e) {
        const std::int32_t tw = twin_[3 * std::size_t(t) + std::size_t(e)];
        if (tw >= 0 && holds(std::size_t(tw / 3), p[1])) {
          out.push_back(t);
          out.push_back(tw / 3);
        }
      }
  if (out.empty() && n == 2) {
    // A skip-one bending spring (the report's): its ends are neighbours of a middle particle.
    // Its support is that particle's fan, so that a cut through the middle particle across the
    // spring parts it, and one along it leaves each side its share.
    const auto rest = [&m](std::int32_t i) { return Vec3(m.rest_x[i], m.rest_y[i], m.rest_z[i]); };
    const Vec3 mid = 0.5 * (rest(p[0]) + rest(p[1]));
    std::int32_t middle = -1;
    for (std::int32_t t : fan_[std::size_t(p[0])])
      for (int c = 0; c < 3; ++c) {
        const std::int32_t q = m.triangles[3 * std::size_t(t) + std::size_t(c)];
        if (q == p[0] || q == p[1]) continue;
        const auto& around = fan_[std::size_t(q)];
        const bool next_to_end = std::any_of(around.begin(), around.end(), [&](std::int32_t u) {
          return holds(std::size_t(u), p[1]);
        });
        if (next_to_end &&
            (middle < 0 || (rest(q) - mid).squaredNorm() < (rest(middle) - mid).squaredNorm()))
          middle = q;
      }
    if (middle >= 0) out = fan_[std::size_t(middle)];
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
}

void Splitter::add_support(Ref r, std::vector<std::int32_t> triangles) {
  auto& list = support_[std::size_t(r.kind)];
  if (std::size_t(r.index) >= list.size()) list.resize(std::size_t(r.index) + 1);
  for (std::int32_t t : triangles) users_[std::size_t(t)].push_back(r);
  list[std::size_t(r.index)] = std::move(triangles);
}

void Splitter::split_vertex(Model& m, State& s, Kinematics& kin, std::int32_t v,
                            std::vector<std::uint8_t>& dirty) {
  std::vector<std::int32_t> tris = fan_[std::size_t(v)];
  std::sort(tris.begin(), tris.end());
  Groups g(tris.size());
  for (std::size_t i = 0; i < tris.size(); ++i)
    for (int e = 0; e < 3; ++e) {
      const std::size_t slot = 3 * std::size_t(tris[i]) + std::size_t(e);
      if (m.triangles[slot] != v && m.triangles[next_slot(slot)] != v) continue;
      const std::int32_t tw = twin(slot);
      if (tw < 0) continue;
      const auto j = std::find(tris.begin(), tris.end(), tw / 3) - tris.begin();
      if (std::size_t(j) < tris.size()) g.join(std::int32_t(i), std::int32_t(j));
    }
  std::vector<std::vector<std::int32_t>> groups;
  std::vector<std::int32_t> group_of(tris.size(), -1);
  for (std::size_t i = 0; i < tris.size(); ++i) {
    const std::int32_t root = g.find(std::int32_t(i));
    if (group_of[std::size_t(root)] < 0) {
      group_of[std::size_t(root)] = std::int32_t(groups.size());
      groups.emplace_back();
    }
    groups[std::size_t(group_of[std::size_t(root)])].push_back(tris[i]);
  }
  if (groups.size() < 2) return;
  double total = 0.0;
  for (std::int32_t t : tris) total += area_[std::size_t(t)];
  const double mass = m.mass[std::size_t(v)], area = m.area[std::size_t(v)];
  double given_mass = 0.0, given_area = 0.0;
  for (std::size_t k = 1; k < groups.size(); ++k) {
    double share = 0.0;
    for (std::int32_t t : groups[k]) share += area_[std::size_t(t)];
    // Half by area, half evenly: a copy holding one thin triangle of the fan keeps enough mass
    // for the explicit solvers' time step (its springs are halved, its mass not below a
    // quarter), and the copies still add up to the original's mass.
    share = 0.5 * share / total + 0.5 / double(groups.size());
    const std::int32_t q = std::int32_t(m.particle_count++);
    const auto sv = std::size_t(v);
    for (auto* a : {&m.rest_x, &m.rest_y, &m.rest_z, &m.u, &m.v}) a->push_back((*a)[sv]);
    m.mass.push_back(mass * share);
    m.area.push_back(area * share);
    given_mass += m.mass.back();
    given_area += m.area.back();
    if (!m.grid_index.empty()) m.grid_index.push_back(m.grid_index[sv]);
    for (auto* a : {&s.x, &s.y, &s.z, &s.vx, &s.vy, &s.vz}) a->push_back((*a)[sv]);
    s.inv_mass.push_back(s.inv_mass[sv] == 0.0 ? 0.0 : 1.0 / m.mass.back());
    kin.add_copy(v, q);
    origin_.push_back(origin_[sv]);
    touched_.push_back(1);
    split_[std::size_t(origin_[sv])] = 1;
    for (std::int32_t t : groups[k]) {
      for (int j = 0; j < 3; ++j)
        if (m.triangles[3 * std::size_t(t) + j] == v) m.triangles[3 * std::size_t(t) + j] = q;
      dirty[std::size_t(t)] = 1;
    }
    fan_.push_back(groups[k]);
  }
  for (std::int32_t t : groups[0]) dirty[std::size_t(t)] = 1;
  fan_[std::size_t(v)] = groups[0];
  m.mass[std::size_t(v)] = mass - given_mass;  // the copies' masses add up to the original's
  m.area[std::size_t(v)] = area - given_area;
  if (s.inv_mass[std::size_t(v)] != 0.0) s.inv_mass[std::size_t(v)] = 1.0 / m.mass[std::size_t(v)];
}

// One connected group of an element's support after a cut: its triangles, their rest area, and
// the copy of each of the element's particles among its corners (-1 where it has none).
struct Splitter::Side {
  std::vector<std::int32_t> triangles;
  double area = 0.0;
  std::int32_t particle[4] = {-1, -1, -1, -1};
  bool covers = true;  // it holds a copy of every particle, and only one of each
};

bool Splitter::alive(const Model& m, const State& s, Ref r) {
  const auto k = std::size_t(r.index);
  switch (r.kind) {
    case Kind::kSpring:
      return !s.broken[k];
    case Kind::kAngleSpring:
      return m.angles.stiffness[k] > 0.0;
    case Kind::kHinge:
      return m.hinges.stiffness[k] > 0.0;
  }
  return false;
}

// The support's triangles grouped by the edges still uncut between them, in the order of their
// first triangles; `total` is the support's rest area.
std::vector<Splitter::Side> Splitter::group_support(const std::vector<std::int32_t>& support,
                                                    double& total) const {
  Groups g(support.size());
  for (std::size_t i = 0; i < support.size(); ++i)
    for (int e = 0; e < 3; ++e) {
      const std::int32_t tw = twin(3 * std::size_t(support[i]) + std::size_t(e));
      if (tw < 0) continue;
      const auto j = std::find(support.begin(), support.end(), tw / 3) - support.begin();
      if (std::size_t(j) < support.size()) g.join(std::int32_t(i), std::int32_t(j));
    }
  std::vector<Side> sides;
  std::vector<std::int32_t> side_of(support.size(), -1);
  for (std::size_t i = 0; i < support.size(); ++i) {
    const std::int32_t root = g.find(std::int32_t(i));
    if (side_of[std::size_t(root)] < 0) {
      side_of[std::size_t(root)] = std::int32_t(sides.size());
      sides.emplace_back();
    }
    Side& side = sides[std::size_t(side_of[std::size_t(root)])];
    side.triangles.push_back(support[i]);
    side.area += area_[std::size_t(support[i])];
    total += area_[std::size_t(support[i])];
  }
  return sides;
}

// Which copy of each of the element's particles the side holds; a side with none of one, or two
// copies of one (ambiguous), does not cover the element.
void Splitter::find_copies(const Model& m, Ref r, Side& side) const {
  const int n = arity(r.kind);
  for (int j = 0; j < n && side.covers; ++j) {
    const std::int32_t o = origin_[std::size_t(particle(m, r, j))];
    for (std::int32_t t : side.triangles)
      for (int c = 0; c < 3; ++c) {
        const std::int32_t q = m.triangles[3 * std::size_t(t) + c];
        if (origin_[std::size_t(q)] != o) continue;
        if (side.particle[j] >= 0 && side.particle[j] != q) side.covers = false;  // ambiguous
        side.particle[j] = q;
      }
    if (side.particle[j] < 0) side.covers = false;
  }
}

// An element that spans the cut: a spring keeps its slot, broken, with k = c = 0 (as the
// threshold rule leaves it); a bending element keeps k = 0.
void Splitter::break_element(Model& m, State& s, Ref r) {
  const auto k = std::size_t(r.index);
  switch (r.kind) {
    case Kind::kSpring:
      s.broken[k] = 1;
      s.stiffness[k] = s.damping[k] = 0.0;
      ++s.broken_count;
      break;
    case Kind::kAngleSpring:
      m.angles.stiffness[k] = 0.0;
      break;
    case Kind::kHinge:
      m.hinges.stiffness[k] = 0.0;
      break;
  }
}

// Appends a copy of element r with zero stiffness (and damping) and unset particles.
Splitter::Ref Splitter::copy_element(Model& m, State& s, Ref r) {
  const auto k = std::size_t(r.index);
  Ref at = r;
  switch (r.kind) {
    case Kind::kSpring: {
      Springs& sp = m.springs;
      at.index = std::int32_t(sp.size());
      sp.a.push_back(0), sp.b.push_back(0);
      sp.rest.push_back(sp.rest[k]);
      sp.stiffness.push_back(0.0), sp.damping.push_back(0.0);
      sp.kind.push_back(sp.kind[k]);
      s.broken.push_back(0), s.stiffness.push_back(0.0), s.damping.push_back(0.0);
      break;
    }
    case Kind::kAngleSpring:
      at.index = std::int32_t(m.angles.size());
      for (auto* a : {&m.angles.a, &m.angles.b, &m.angles.c}) a->push_back(0);
      m.angles.stiffness.push_back(0.0);
      break;
    case Kind::kHinge:
      at.index = std::int32_t(m.hinges.size());
      for (auto* a : {&m.hinges.a, &m.hinges.b, &m.hinges.c, &m.hinges.d}) a->push_back(0);
      m.hinges.rest_angle.push_back(m.hinges.rest_angle[k]);
      m.hinges.stiffness.push_back(0.0);
      break;
  }
  return at;
}

void Splitter::place(Model& m, Ref r, const Side& side) {
  for (int j = 0; j < arity(r.kind); ++j) *particles(m, r, j) = side.particle[j];
}

// An element along the cut: each side that holds it keeps a copy (the first side the element
// itself), its stiffness and damping scaled by the side's share of the support's area.
void Splitter::share_element(Model& m, State& s, Ref r, const std::vector<const Side*>& kept,
                             double total) {
  const auto k = std::size_t(r.index);
  Springs& sp = m.springs;
  double base[4] = {0.0, 0.0, 0.0, 0.0};
  if (r.kind == Kind::kSpring)
    base[0] = sp.stiffness[k], base[1] = sp.damping[k], base[2] = s.stiffness[k],
    base[3] = s.damping[k];
  else
    base[0] = r.kind == Kind::kAngleSpring ? m.angles.stiffness[k] : m.hinges.stiffness[k];
  for (std::size_t i = 0; i < kept.size(); ++i) {
    const Side& side = *kept[i];
    const double share = side.area / total;
    const Ref at = i > 0 ? copy_element(m, s, r) : r;
    const auto at_k = std::size_t(at.index);
    if (r.kind == Kind::kSpring) {
      sp.stiffness[at_k] = base[0] * share, sp.damping[at_k] = base[1] * share;
      s.stiffness[at_k] = base[2] * share, s.damping[at_k] = base[3] * share;
      retarget_slots(m, side.triangles, r.index, at.index);
    } else if (r.kind == Kind::kAngleSpring) {
      m.angles.stiffness[at_k] = base[0] * share;
    } else {
      m.hinges.stiffness[at_k] = base[0] * share;
    }
    place(m, at, side);
    if (i == 0)
      support_[std::size_t(r.kind)][k] = side.triangles;
    else
      add_support(at, side.triangles);
  }
}

void Splitter::settle_element(Model& m, State& s, Ref r) {
  if (!alive(m, s, r)) return;
  // A copy: sharing the element rewrites its support.
  const std::vector<std::int32_t> support = support_[std::size_t(r.kind)][std::size_t(r.index)];
  if (support.empty()) return;
  double total = 0.0;
  std::vector<Side> sides = group_support(support, total);
  for (Side& side : sides) find_copies(m, r, side);
  std::vector<const Side*> kept;
  for (const Side& side : sides)
    if (side.covers) kept.push_back(&side);
  if (kept.empty()) {  // the element spans the cut
    break_element(m, s, r);
    return;
  }
  if (sides.size() == 1) {
    place(m, r, *kept[0]);
    return;
  }
  share_element(m, s, r, kept, total);
  if (r.kind == Kind::kSpring)  // the sides that let it go no longer have a spring on that edge
    for (const Side& side : sides)
      if (!side.covers) retarget_slots(m, side.triangles, r.index, -1);
}

bool Splitter::cut(Model& m, State& s, Kinematics& kin, const std::vector<std::int32_t>& slots,
                   const std::vector<double>& loads, double time, int frame,
                   std::vector<TearRecord>& log) {
  std::vector<std::uint8_t> dirty(area_.size(), 0);
  std::vector<std::int32_t> vertices;
  const std::size_t first = log.size();
  std::vector<std::int32_t> sides;  // per record: its two slots
  for (std::size_t i = 0; i < slots.size(); ++i) {
    const auto slot = std::size_t(slots[i]);
    const std::int32_t tw = twin(slot);
    if (tw < 0) continue;
    const std::int32_t a = m.triangles[slot], b = m.triangles[next_slot(slot)];
    TearRecord rec;
    rec.time = time;
    rec.frame = frame;
    rec.a = std::min(origin_[std::size_t(a)], origin_[std::size_t(b)]);
    rec.b = std::max(origin_[std::size_t(a)], origin_[std::size_t(b)]);
    rec.position = 0.5 * Vec3(s.x[a] + s.x[b], s.y[a] + s.y[b], s.z[a] + s.z[b]);
    rec.load = loads.empty() ? 0.0 : loads[i];
    rec.force = rec.load * Vec3(m.rest_x[a] - m.rest_x[b], m.rest_y[a] - m.rest_y[b],
                                m.rest_z[a] - m.rest_z[b])
                               .norm();
    log.push_back(rec);
    sides.push_back(std::int32_t(slot));
    sides.push_back(tw);
    cut_[slot] = cut_[std::size_t(tw)] = 1;
    dirty[slot / 3] = dirty[std::size_t(tw) / 3] = 1;
    vertices.push_back(a);
    vertices.push_back(b);
  }
  if (vertices.empty()) return false;
  std::sort(vertices.begin(), vertices.end());
  vertices.erase(std::unique(vertices.begin(), vertices.end()), vertices.end());
  for (std::int32_t v : vertices) touched_[std::size_t(v)] = 1;
  for (std::int32_t v : vertices) split_vertex(m, s, kin, v, dirty);
  std::vector<Ref> touched;
  for (std::size_t t = 0; t < dirty.size(); ++t)
    if (dirty[t]) touched.insert(touched.end(), users_[t].begin(), users_[t].end());
  std::sort(touched.begin(), touched.end());
  touched.erase(std::unique(touched.begin(), touched.end()), touched.end());
  for (Ref r : touched) settle_element(m, s, r);
  std::vector<std::int32_t> piece;
  count_pieces(m, s, piece);
  for (std::size_t i = first; i < log.size(); ++i) {
    const std::size_t j = 2 * (i - first);
    log[i].piece_a = piece[std::size_t(m.triangles[std::size_t(sides[j])])];
    log[i].piece_b = piece[std::size_t(m.triangles[std::size_t(sides[j + 1])])];
  }
  return true;
}

std::size_t count_pieces(const Model& m, const State& s, std::vector<std::int32_t>& of) {
  Groups g(m.particle_count);
  for (std::size_t t = 0; t + 2 < m.triangles.size(); t += 3) {
    g.join(m.triangles[t], m.triangles[t + 1]);
    g.join(m.triangles[t], m.triangles[t + 2]);
  }
  for (std::size_t k = 0; k < m.springs.size(); ++k)
    if (!s.broken[k]) g.join(m.springs.a[k], m.springs.b[k]);
  for (std::size_t k = 0; k < m.angles.size(); ++k)
    if (m.angles.stiffness[k] > 0.0)
      g.join(m.angles.a[k], m.angles.b[k]), g.join(m.angles.b[k], m.angles.c[k]);
  for (std::size_t k = 0; k < m.hinges.size(); ++k)
    if (m.hinges.stiffness[k] > 0.0) {
      g.join(m.hinges.a[k], m.hinges.b[k]);
      g.join(m.hinges.a[k], m.hinges.c[k]);
      g.join(m.hinges.a[k], m.hinges.d[k]);
    }
  of.assign(m.particle_count, -1);
  std::vector<std::int32_t> number(m.particle_count, -1);
  std::size_t count = 0;
  for (std::size_t i = 0; i < m.particle_count; ++i) {
    const auto root = std::size_t(g.find(std::int32_t(i)));  // the piece's lowest particle
    if (number[root] < 0) number[root] = std::int32_t(count++);
    of[i] = number[root];
  }
  return count;
}

std::vector<std::int32_t> Splitter::path(const Model& m, const State& s, const Vec3& from,
                                         const Vec3& to, bool at_rest) const {
  const std::size_t n = m.particle_count;
  auto pos = [&](std::int32_t i) {
    const auto k = std::size_t(i);
    return at_rest ? Vec3(m.rest_x[k], m.rest_y[k], m.rest_z[k]) : Vec3(s.x[k], s.y[k], s.z[k]);
  };
  auto nearest = [&](const Vec3& p) {
    std::int32_t best = 0;
    double d = 1e300;
    for (std::size_t i = 0; i < n; ++i) {
      const double di = (pos(std::int32_t(i)) - p).squaredNorm();
      if (di < d) d = di, best = std::int32_t(i);
    }
    return best;
  };
  // Interior uncut edges as a graph, each once.
  std::vector<std::vector<std::pair<std::int32_t, std::int32_t>>> next(n);  // (vertex, slot)
  for (std::size_t slot = 0; slot < twin_.size(); ++slot) {
    const std::int32_t tw = twin(slot);
    if (tw < 0 || std::size_t(tw) < slot) continue;
    const std::int32_t a = m.triangles[slot], b = m.triangles[next_slot(slot)];
    next[std::size_t(a)].push_back({b, std::int32_t(slot)});
    next[std::size_t(b)].push_back({a, std::int32_t(slot)});
  }
  const std::int32_t start = nearest(from), goal = nearest(to);
  std::vector<double> dist(n, 1e300);
  std::vector<std::int32_t> via(n, -1);
  using Item = std::pair<double, std::int32_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> open;
  dist[std::size_t(start)] = 0.0;
  open.push({0.0, start});
  while (!open.empty()) {
    const auto [d, v] = open.top();
    open.pop();
    if (d > dist[std::size_t(v)]) continue;
    if (v == goal) break;
    for (const auto& [w, slot] : next[std::size_t(v)]) {
      const Vec3 pv = pos(v), pw = pos(w);
      const double cost = (pw - pv).norm() + 4.0 * segment_distance(0.5 * (pv + pw), from, to);
      if (d + cost < dist[std::size_t(w)]) {
        dist[std::size_t(w)] = d + cost;
        via[std::size_t(w)] = slot;
        open.push({d + cost, w});
      }
    }
  }
  std::vector<std::int32_t> out;
  if (start == goal || via[std::size_t(goal)] < 0) return out;
  for (std::int32_t v = goal; v != start;) {
    const auto slot = std::size_t(via[std::size_t(v)]);
    out.push_back(std::int32_t(slot));
    const std::int32_t a = m.triangles[slot], b = m.triangles[next_slot(slot)];
    v = a == v ? b : a;
  }
  std::reverse(out.begin(), out.end());
  return out;
}

}  // namespace drape::detail
