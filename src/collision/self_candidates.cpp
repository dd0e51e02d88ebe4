// Self-collision's candidate pairs: a tree over the rest shape's triangles, refitted with boxes
// and normal cones at each rebuild, whose walk skips patches that cannot touch themselves (a
// height field, Volino & Magnenat-Thalmann 1994) and pairs of such patches that are joined; the
// walk's top is serial and its tasks run on the threads, each into its own lists, joined in
// task order. The list is kept while no vertex has moved more than half the search margin
// since it was found (so no pair outside it can have come within the thickness).
#include "collision/self_candidates.h"

#include "collision/collider.h"

#include <omp.h>
#include <algorithm>
#include <cmath>
#include <map>

namespace drape::detail {

namespace {

constexpr double kPi = 3.14159265358979323846;
// A patch whose normals all lie within 60 degrees of one axis is a height field over the plane
// normal to it and cannot touch itself (Volino & Magnenat-Thalmann 1994, "Efficient
// self-collision detection on smoothly discretized surface animations using geometrical shape
// regularity"); its pairs are skipped. (Their test asks below 90 degrees and a contour that
// does not cross itself in projection; the stricter angle, and the unsafe vertices of refit,
// stand in for the contour test.)
constexpr double kFlatCone = kPi / 3.0;

// A cone holding cones (a1, h1) and (a2, h2), with unit axes and half-angles in radians: about
// the bisector of the axes (Provot 1997, "Collision and self-collision handling in cloth model
// dedicated to design garments", section 3: normal cones merged up the tree).
void merge_cones(const Vec3& a1, double h1, const Vec3& a2, double h2, Vec3& axis, double& half) {
  const Vec3 sum = a1 + a2;
  const double len = sum.norm();
  half = std::max(h1, h2) + 0.5 * std::acos(std::clamp(a1.dot(a2), -1.0, 1.0));
  if (half >= kPi || !(len > 1e-9)) {
    axis = a1, half = kPi;
    return;
  }
  axis = sum / len;
}

// Whether cones (a1, h1) and (a2, h2) fit in one of half-angle below `limit` (the smallest
// such cone has half-angle max(h1, h2, (angle between axes + h1 + h2) / 2)).
bool cones_within(const Vec3& a1, double h1, const Vec3& a2, double h2, double limit) {
  if (h1 >= limit || h2 >= limit) return false;
  return std::acos(std::clamp(a1.dot(a2), -1.0, 1.0)) + h1 + h2 < 2.0 * limit;
}

}  // namespace

SelfCandidates::SelfCandidates(const Model& model, const CollisionSettings& settings)
    : thickness_(settings.self_thickness), reach_(2.0 * settings.self_thickness) {
  topology_changed(model);
}

void SelfCandidates::topology_changed(const Model& model) {
  find_edges(model);
  find_thin_limits(model);
  build_tree(model);
  find_borders(model);
  built_x_.clear();  // rebuild the candidates at the next step
}

// Each edge once, and which triangle tests each edge and each vertex: the first that holds it.
void SelfCandidates::find_edges(const Model& model) {
  const std::size_t nt = model.triangles.size() / 3;
  std::map<std::pair<std::int32_t, std::int32_t>, std::int32_t> seen;
  std::vector<std::uint8_t> vertex_seen(model.rest_x.size(), 0);
  edges_.clear();
  corner_edge_.assign(3 * nt, -1);
  owns_.assign(nt, 0);
  for (std::size_t t = 0; t < nt; ++t)
    for (int k = 0; k < 3; ++k) {
      const std::int32_t a = model.triangles[3 * t + k], b = model.triangles[3 * t + (k + 1) % 3];
      const auto [it, added] =
          seen.emplace(std::pair{std::min(a, b), std::max(a, b)}, std::int32_t(edges_.size() / 2));
      if (added) {
        edges_.push_back(std::min(a, b));
        edges_.push_back(std::max(a, b));
        owns_[t] |= std::uint8_t(8 << k);
      }
      corner_edge_[3 * t + k] = it->second;
      if (!vertex_seen[std::size_t(a)])
        vertex_seen[std::size_t(a)] = 1, owns_[t] |= std::uint8_t(1 << k);
    }
}

void SelfCandidates::find_thin_limits(const Model& model) {
  const std::size_t nt = model.triangles.size() / 3;
  thin_limit2_.resize(3 * nt);
  for (std::size_t t = 0; t < nt; ++t) {
    const std::int32_t* v = &model.triangles[3 * t];
    const Vec3 a = rest(model, v[0]), b = rest(model, v[1]), c = rest(model, v[2]);
    const double area2 = (b - a).cross(c - a).squaredNorm();  // (2 x area)^2
    const Vec3 side[3] = {b - a, c - b, a - c};
    for (std::size_t k = 0; k < 3; ++k) {
      const double len2 = side[k].squaredNorm();
      thin_limit2_[3 * t + k] =
          std::min(kThin * kThin * reach_ * reach_, len2 > 0.0 ? 0.49 * area2 / len2 : 0.0);
    }
  }
}

// Top down on the rest shape: each node's triangles split at the median of their centroids
// along the longest side of the centroids' box, so that nodes are compact patches of cloth.
void SelfCandidates::build_tree(const Model& m) {
  constexpr std::int32_t kLeaf = 4;
  const std::size_t nt = m.triangles.size() / 3;
  tree_tris_.resize(nt);
  std::vector<Vec3> centre(nt);
  for (std::size_t t = 0; t < nt; ++t) {
    tree_tris_[t] = std::int32_t(t);
    const std::int32_t* v = &m.triangles[3 * t];
    centre[t] = (rest(m, v[0]) + rest(m, v[1]) + rest(m, v[2])) / 3.0;
  }
  nodes_.clear();
  nodes_.reserve(2 * nt / kLeaf + 1);
  // Depth first, so that a node's first child is the node after it; balanced, so the depth
  // is about log2(triangles / 4).
  auto build = [&](auto& self, std::int32_t first, std::int32_t count) -> void {
    const std::size_t node = nodes_.size();
    nodes_.push_back(
        Node{Box{Vec3::Zero(), Vec3::Zero()}, Vec3::UnitZ(), 0.0, first, count, -1, 0, 0});
    if (count <= kLeaf) return;
    Vec3 lo = Vec3::Constant(1e300), hi = Vec3::Constant(-1e300);
    for (std::int32_t k = first; k < first + count; ++k) {
      lo = lo.cwiseMin(centre[std::size_t(tree_tris_[std::size_t(k)])]);
      hi = hi.cwiseMax(centre[std::size_t(tree_tris_[std::size_t(k)])]);
    }
    int axis = 0;
    (hi - lo).maxCoeff(&axis);
    const std::int32_t half = count / 2;
    std::int32_t* begin = tree_tris_.data() + first;
    std::nth_element(begin, begin + half, begin + count, [&](std::int32_t x, std::int32_t y) {
      const double cx = centre[std::size_t(x)][axis], cy = centre[std::size_t(y)][axis];
      return cx < cy || (cx == cy && x < y);
    });
    self(self, first, half);
    nodes_[node].right = std::int32_t(nodes_.size());
    self(self, first + half, count - half);
  };
  if (nt > 0) build(build, 0, std::int32_t(nt));
}

// Border vertices: those of the node's triangles that fewer of the node's triangles hold than
// the whole mesh does.
void SelfCandidates::find_borders(const Model& m) {
  std::vector<std::int32_t> uses(m.rest_x.size(), 0), local;
  for (std::int32_t v : m.triangles) ++uses[std::size_t(v)];
  borders_.clear();
  for (Node& node : nodes_) {
    local.clear();
    for (std::int32_t k = node.first; k < node.first + node.count; ++k)
      for (int c = 0; c < 3; ++c)
        local.push_back(m.triangles[3 * std::size_t(tree_tris_[std::size_t(k)]) + std::size_t(c)]);
    std::sort(local.begin(), local.end());
    node.border_first = std::int32_t(borders_.size());
    for (std::size_t i = 0; i < local.size();) {
      std::size_t j = i;
      while (j < local.size() && local[j] == local[i]) ++j;
      if (std::int32_t(j - i) < uses[std::size_t(local[i])]) borders_.push_back(local[i]);
      i = j;
    }
    node.border_count = std::int32_t(borders_.size()) - node.border_first;
  }
}

// Whether two nodes share a vertex (a merge of their sorted border lists).
bool SelfCandidates::touching(const Node& a, const Node& b) const {
  const std::int32_t* p = borders_.data() + a.border_first;
  const std::int32_t* pe = p + a.border_count;
  const std::int32_t* q = borders_.data() + b.border_first;
  const std::int32_t* qe = q + b.border_count;
  while (p < pe && q < qe) {
    if (*p == *q) return true;
    if (*p < *q)
      ++p;
    else
      ++q;
  }
  return false;
}

// Boxes and normal cones from the current positions, leaves first (children come after their
// parent in nodes_).
void SelfCandidates::refit(const Model& m, const State& s) {
  refit_triangles(m, s);
  mark_unsafe(m, s.x.size());
  for (std::size_t i = nodes_.size(); i-- > 0;) {
    Node& node = nodes_[i];
    if (node.right < 0) {
      refit_leaf(m, node);
      continue;
    }
    const Node& l = nodes_[i + 1];
    const Node& r = nodes_[std::size_t(node.right)];
    node.box = {l.box.lo.cwiseMin(r.box.lo), l.box.hi.cwiseMax(r.box.hi)};
    merge_cones(l.axis, l.half, r.axis, r.half, node.axis, node.half);
  }
}

// Each triangle's box (grown by half the reach), unit normal, and whether it is thin.
void SelfCandidates::refit_triangles(const Model& m, const State& s) {
  const std::ptrdiff_t nt = std::ptrdiff_t(m.triangles.size() / 3);
  tri_box_.resize(std::size_t(nt));
  tri_normal_.resize(std::size_t(nt));
  thin_.resize(std::size_t(nt));
  const double pad = 0.5 * reach_;
#pragma omp parallel for schedule(static) num_threads(threads_) if (nt > 2048)
  for (std::ptrdiff_t t = 0; t < nt; ++t) {
    const std::int32_t* v = &m.triangles[3 * std::size_t(t)];
    const Vec3 a = at(s, v[0]), b = at(s, v[1]), c = at(s, v[2]);
    tri_box_[std::size_t(t)] = {a.cwiseMin(b).cwiseMin(c) - Vec3::Constant(pad),
                                a.cwiseMax(b).cwiseMax(c) + Vec3::Constant(pad)};
    const Vec3 n = (b - a).cross(c - a);
    const double len = n.norm();
    tri_normal_[std::size_t(t)] = len > 0.0 ? Vec3(n / len) : Vec3::Zero();
    const Vec3 side[3] = {b - a, c - b, a - c};
    std::uint8_t thin = 0;
    for (std::size_t k = 0; k < 3; ++k)
      thin |= len * len < thin_limit2_[3 * std::size_t(t) + k] * side[k].squaredNorm();
    thin_[std::size_t(t)] = thin;
  }
}

// A vertex is unsafe when a triangle around it is thin, or when the triangles around it turn
// through more than the flat cone (a crease there): a patch holding one of its triangles may
// meet itself around that crease, outside the patch.
void SelfCandidates::mark_unsafe(const Model& m, std::size_t particles) {
  const std::ptrdiff_t nt = std::ptrdiff_t(m.triangles.size() / 3);
  fan_.assign(particles, Vec3::Zero());
  unsafe_.assign(particles, 0);
  for (std::ptrdiff_t t = 0; t < nt; ++t)
    for (std::size_t k = 0; k < 3; ++k) {
      const std::size_t v = std::size_t(m.triangles[3 * std::size_t(t) + k]);
      fan_[v] += tri_normal_[std::size_t(t)];
      unsafe_[v] |= thin_[std::size_t(t)];
    }
  const double cos_flat = std::cos(kFlatCone);
  for (std::ptrdiff_t t = 0; t < nt; ++t)
    for (std::size_t k = 0; k < 3; ++k) {
      const std::size_t v = std::size_t(m.triangles[3 * std::size_t(t) + k]);
      const double len = fan_[v].norm();
      if (!(len > 0.0) || tri_normal_[std::size_t(t)].dot(fan_[v]) < cos_flat * len) unsafe_[v] = 1;
    }
}

// A leaf's box and the cone about its mean normal; pi when a triangle is degenerate or unsafe.
void SelfCandidates::refit_leaf(const Model& m, Node& node) const {
  Box box = tri_box_[std::size_t(tree_tris_[std::size_t(node.first)])];
  Vec3 sum = Vec3::Zero();
  bool degenerate = false;
  for (std::int32_t k = node.first; k < node.first + node.count; ++k) {
    const std::size_t t = std::size_t(tree_tris_[std::size_t(k)]);
    box.lo = box.lo.cwiseMin(tri_box_[t].lo), box.hi = box.hi.cwiseMax(tri_box_[t].hi);
    const std::int32_t* v = &m.triangles[3 * t];
    degenerate |= tri_normal_[t].squaredNorm() == 0.0 || unsafe_[std::size_t(v[0])] ||
                  unsafe_[std::size_t(v[1])] || unsafe_[std::size_t(v[2])];
    sum += tri_normal_[t];
  }
  node.box = box;
  const double len = sum.norm();
  if (degenerate || !(len > 1e-9)) {
    node.axis = Vec3::UnitZ(), node.half = kPi;
    return;
  }
  node.axis = sum / len;
  double lowest = 1.0;
  for (std::int32_t k = node.first; k < node.first + node.count; ++k)
    lowest = std::min(lowest, node.axis.dot(tri_normal_[std::size_t(tree_tris_[std::size_t(k)])]));
  node.half = std::acos(std::clamp(lowest, -1.0, 1.0));
}

// Whether no pair between the two nodes can be within the reach: their boxes are apart, or
// they are joined and their normals together stay within the flat cone (one height field).
bool SelfCandidates::apart(const Node& a, const Node& b) const {
  return !overlap(a.box, b.box) ||
         (cones_within(a.axis, a.half, b.axis, b.half, kFlatCone) && touching(a, b));
}

// The top of the walk, serial: the pieces of at most kTask triangles a side it ends in become
// tasks (b < 0: node a against itself), in a fixed order.
void SelfCandidates::plan(std::int32_t a, std::int32_t b) {
  const Node& na = nodes_[std::size_t(a)];
  if (b < 0) {
    if (na.half < kFlatCone) return;
    if (na.count <= kTask) {
      tasks_.push_back({a, b});
      return;
    }
    plan(a + 1, -1);
    plan(na.right, -1);
    plan(a + 1, na.right);
    return;
  }
  const Node& nb = nodes_[std::size_t(b)];
  if (apart(na, nb)) return;
  if (na.count <= kTask && nb.count <= kTask) {
    tasks_.push_back({a, b});
    return;
  }
  if (na.count >= nb.count) {
    plan(a + 1, b);
    plan(na.right, b);
  } else {
    plan(a, b + 1);
    plan(a, nb.right);
  }
}

void SelfCandidates::self_test(const Model& m, const State& s, std::int32_t i, Found& out) const {
  const Node& node = nodes_[std::size_t(i)];
  if (node.half < kFlatCone) return;
  if (node.right < 0) {
    for (std::int32_t a = node.first; a < node.first + node.count; ++a)
      for (std::int32_t b = a + 1; b < node.first + node.count; ++b)
        triangle_pair(m, s, tree_tris_[std::size_t(a)], tree_tris_[std::size_t(b)], out);
    return;
  }
  self_test(m, s, i + 1, out);
  self_test(m, s, node.right, out);
  pair_test(m, s, i + 1, node.right, out);
}

void SelfCandidates::pair_test(const Model& m, const State& s, std::int32_t a, std::int32_t b,
                               Found& out) const {
  const Node& na = nodes_[std::size_t(a)];
  const Node& nb = nodes_[std::size_t(b)];
  if (apart(na, nb)) return;
  if (na.right < 0 && nb.right < 0) {
    for (std::int32_t i = na.first; i < na.first + na.count; ++i)
      for (std::int32_t j = nb.first; j < nb.first + nb.count; ++j)
        triangle_pair(m, s, tree_tris_[std::size_t(i)], tree_tris_[std::size_t(j)], out);
    return;
  }
  if (nb.right < 0 || (na.right >= 0 && na.count >= nb.count)) {  // open the larger one
    pair_test(m, s, a + 1, b, out);
    pair_test(m, s, na.right, b, out);
  } else {
    pair_test(m, s, a, b + 1, out);
    pair_test(m, s, a, nb.right, out);
  }
}

// The vertices and edges each of two distinct triangles tests, against the other's.
void SelfCandidates::triangle_pair(const Model& m, const State& s, std::int32_t ta, std::int32_t tb,
                                   Found& out) const {
  if (!overlap(tri_box_[std::size_t(ta)], tri_box_[std::size_t(tb)])) return;
  const std::uint8_t oa = owns_[std::size_t(ta)], ob = owns_[std::size_t(tb)];
  for (int k = 0; k < 3; ++k) {
    if (oa & (1 << k)) vertex_candidate(m, s, m.triangles[3 * std::size_t(ta) + k], tb, out);
    if (ob & (1 << k)) vertex_candidate(m, s, m.triangles[3 * std::size_t(tb) + k], ta, out);
  }
  for (int k = 0; k < 3; ++k) {
    if (!(oa & (8 << k))) continue;
    for (int l = 0; l < 3; ++l)
      if (ob & (8 << l))
        edge_candidate(m, s, corner_edge_[3 * std::size_t(ta) + k],
                       corner_edge_[3 * std::size_t(tb) + l], out);
  }
}

void SelfCandidates::vertex_candidate(const Model& m, const State& s, std::int32_t p,
                                      std::int32_t t, Found& out) const {
  const std::int32_t* v = &m.triangles[3 * std::size_t(t)];
  if (v[0] == p || v[1] == p || v[2] == p) return;
  const Vec3 x = at(s, p);
  const Box& b = tri_box_[std::size_t(t)];  // grown by half the reach already
  if (box_gap(x, x, b.lo, b.hi) > 0.5 * reach_) return;
  TriangleFeature feature;
  const Vec3 q = closest_on_triangle(x, at(s, v[0]), at(s, v[1]), at(s, v[2]), feature);
  if ((x - q).squaredNorm() >= reach_ * reach_) return;
  // Pairs nearer than the thickness at rest are neighbours, not contacts.
  const double h = thickness_;
  const Vec3 r = rest(m, p);
  if ((r - closest_on_triangle(r, rest(m, v[0]), rest(m, v[1]), rest(m, v[2]), feature))
          .squaredNorm() < h * h)
    return;
  out.vt.push_back(p);
  out.vt.push_back(t);
}

void SelfCandidates::edge_candidate(const Model& m, const State& s, std::int32_t e, std::int32_t f,
                                    Found& out) const {
  const std::int32_t a = edges_[2 * std::size_t(e)], b = edges_[2 * std::size_t(e) + 1];
  const std::int32_t c = edges_[2 * std::size_t(f)], d = edges_[2 * std::size_t(f) + 1];
  if (a == c || a == d || b == c || b == d) return;
  const Vec3 pa = at(s, a), pb = at(s, b), pc = at(s, c), pd = at(s, d);
  // Boxes first: edges further apart than the reach along an axis are not candidates.
  if (box_gap(pa.cwiseMin(pb), pa.cwiseMax(pb), pc.cwiseMin(pd), pc.cwiseMax(pd)) > reach_) return;
  double u = 0.0, w = 0.0;
  closest_segments(pa, pb, pc, pd, u, w);
  if ((pa + u * (pb - pa) - pc - w * (pd - pc)).squaredNorm() >= reach_ * reach_) return;
  const double h = thickness_;
  closest_segments(rest(m, a), rest(m, b), rest(m, c), rest(m, d), u, w);
  if ((rest(m, a) + u * (rest(m, b) - rest(m, a)) - rest(m, c) - w * (rest(m, d) - rest(m, c)))
          .squaredNorm() < h * h)
    return;
  out.ee.push_back(e);
  out.ee.push_back(f);
}

// Candidates stay valid while every vertex's displacement since they were found is within
// half the margin of one common displacement c (the mean): then no two points of the cloth
// have come nearer each other by more than the margin. (A sheet falling or sliding as a
// whole keeps its list.)
bool SelfCandidates::stale(const State& s) const {
  if (built_x_.size() != s.x.size()) return true;
  const std::size_t n = s.x.size();
  double cx = 0.0, cy = 0.0, cz = 0.0;
  for (std::size_t i = 0; i < n; ++i)
    cx += s.x[i] - built_x_[i], cy += s.y[i] - built_y_[i], cz += s.z[i] - built_z_[i];
  cx /= double(n), cy /= double(n), cz /= double(n);
  const double margin = reach_ - thickness_, limit = 0.25 * margin * margin;
  for (std::size_t i = 0; i < n; ++i) {
    const double dx = s.x[i] - built_x_[i] - cx, dy = s.y[i] - built_y_[i] - cy,
                 dz = s.z[i] - built_z_[i] - cz;
    if (dx * dx + dy * dy + dz * dz > limit) return true;
  }
  return false;
}

// Every vertex-triangle and edge-edge pair within the reach, from a walk of the refitted tree:
// its top serial, the tasks it ends in on the threads, each into its own lists, joined in task
// order (the same list for any thread count).
void SelfCandidates::rebuild(const Model& m, const State& s, int threads) {
  threads_ = threads;
  ++rebuilds_;
  built_x_ = s.x, built_y_ = s.y, built_z_ = s.z;
  vt_pairs_.clear();
  ee_pairs_.clear();
  if (nodes_.empty()) return;
  refit(m, s);
  tasks_.clear();
  plan(0, -1);
  if (found_.size() < tasks_.size()) found_.resize(tasks_.size());
  const std::ptrdiff_t count = std::ptrdiff_t(tasks_.size());
#pragma omp parallel for schedule(dynamic) num_threads(threads_) if (count > 1)
  for (std::ptrdiff_t k = 0; k < count; ++k) {
    Found& out = found_[std::size_t(k)];
    out.vt.clear();
    out.ee.clear();
    const Task task = tasks_[std::size_t(k)];
    if (task.b < 0)
      self_test(m, s, task.a, out);
    else
      pair_test(m, s, task.a, task.b, out);
  }
  for (std::ptrdiff_t k = 0; k < count; ++k) {
    const Found& f = found_[std::size_t(k)];
    vt_pairs_.insert(vt_pairs_.end(), f.vt.begin(), f.vt.end());
    ee_pairs_.insert(ee_pairs_.end(), f.ee.begin(), f.ee.end());
  }
}

}  // namespace drape::detail
