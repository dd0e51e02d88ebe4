// Self-collision: candidates from a walk of a tree of normal cones over the triangles, kept while
// no vertex has moved more than half the search margin since they were found (so no pair outside
// the list can have come within the thickness); each step, the candidates within the thickness
// (those whose vertices have not travelled their slack are skipped), then Gauss-Seidel sweeps
// over them. The spatial hash stays for the independent count of intersecting triangles.
#include "collision/self.h"

#include "collision/collider.h"

#include <omp.h>
#include <algorithm>
#include <cmath>
#include <map>

namespace drape::detail {

namespace {

Vec3 at(const State& s, std::int32_t i) {
  return {s.x[i], s.y[i], s.z[i]};
}
Vec3 at(const std::vector<double>& x, const std::vector<double>& y, const std::vector<double>& z,
        std::int32_t i) {
  return {x[i], y[i], z[i]};
}
Vec3 rest(const Model& m, std::int32_t i) {
  return {m.rest_x[i], m.rest_y[i], m.rest_z[i]};
}

// Closest points of segments p1-p2 and q1-q2: parameters s, t in [0, 1] (Ericson,
// "Real-Time Collision Detection" 5.1.9).
void closest_segments(const Vec3& p1, const Vec3& p2, const Vec3& q1, const Vec3& q2, double& s,
                      double& t) {
  const Vec3 d1 = p2 - p1, d2 = q2 - q1, r = p1 - q1;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  const double c = d1.dot(r), b = d1.dot(d2), den = a * e - b * b;
  s = den > 1e-12 * a * e ? std::clamp((b * f - c * e) / den, 0.0, 1.0) : 0.0;
  t = e > 0.0 ? (b * s + f) / e : 0.0;
  if (t < 0.0) {
    t = 0.0;
    s = a > 0.0 ? std::clamp(-c / a, 0.0, 1.0) : 0.0;
  } else if (t > 1.0) {
    t = 1.0;
    s = a > 0.0 ? std::clamp((b - c) / a, 0.0, 1.0) : 0.0;
  }
}

double orient(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  return (b - a).cross(c - a).dot(d - a);
}

// Segment pq crosses the interior of triangle abc (strictly: touching does not count).
bool segment_crosses(const Vec3& p, const Vec3& q, const Vec3& a, const Vec3& b, const Vec3& c) {
  const double op = orient(a, b, c, p), oq = orient(a, b, c, q);
  if (!((op > 0.0 && oq < 0.0) || (op < 0.0 && oq > 0.0))) return false;
  const double s1 = orient(p, q, a, b), s2 = orient(p, q, b, c), s3 = orient(p, q, c, a);
  return (s1 > 0.0 && s2 > 0.0 && s3 > 0.0) || (s1 < 0.0 && s2 < 0.0 && s3 < 0.0);
}

Box triangle_box(const State& s, const std::int32_t* v, double pad) {
  const Vec3 a = at(s, v[0]), b = at(s, v[1]), c = at(s, v[2]);
  return {a.cwiseMin(b).cwiseMin(c) - Vec3::Constant(pad),
          a.cwiseMax(b).cwiseMax(c) + Vec3::Constant(pad)};
}

// The largest gap between boxes [lo_a, hi_a] and [lo_b, hi_b] along an axis (negative where they
// overlap): a lower bound on the distance between what they hold.
double box_gap(const Vec3& lo_a, const Vec3& hi_a, const Vec3& lo_b, const Vec3& hi_b) {
  return std::max((lo_b - hi_a).maxCoeff(), (lo_a - hi_b).maxCoeff());
}

bool overlap(const Box& a, const Box& b) {
  return (a.lo.array() <= b.hi.array()).all() && (b.lo.array() <= a.hi.array()).all();
}

double mean_edge(const Model& m, const State& s) {
  double sum = 0.0;
  const std::size_t n = m.triangles.size();
  for (std::size_t k = 0; k < n; ++k)
    sum += (at(s, m.triangles[k]) - at(s, m.triangles[k % 3 == 2 ? k - 2 : k + 1])).norm();
  return n > 0 ? sum / double(n) : 0.01;
}

}  // namespace

// ---- spatial hash --------------------------------------------------------------------------

std::int64_t SpatialHash::key(std::int64_t i, std::int64_t j, std::int64_t k) const {
  constexpr std::int64_t kBias = 1 << 20, kMask = (1 << 21) - 1;
  return ((i + kBias) & kMask) << 42 | ((j + kBias) & kMask) << 21 | ((k + kBias) & kMask);
}

// The cell of coordinate x; clamped, so that a runaway simulation (coordinates of 1e100 m,
// which the blow-up check then reports) cannot overflow the conversion.
std::int64_t SpatialHash::cell_of(double x) const {
  const double c = std::floor(x * inv_cell_);
  return std::int64_t(std::clamp(std::isfinite(c) ? c : 0.0, -1e9, 1e9));
}

std::int64_t SpatialHash::key(const Vec3& p) const {
  return key(cell_of(p.x()), cell_of(p.y()), cell_of(p.z()));
}

std::size_t SpatialHash::bucket(std::int64_t key) const {
  const std::uint64_t h = std::uint64_t(key) * 0x9E3779B97F4A7C15ull;
  return std::size_t(h >> 32) % (start_.size() - 1);
}

// Each item is entered once, in the cell of its box's low corner, with cells at least as large
// as the largest box: a box that overlaps box B then has its low corner in the cells from
// B.lo - cell to B.hi, two or three per axis, and each pair is met once.
// (A box larger than 8 times the hint, which only a runaway simulation makes, does not grow the
// cells further: its pairs beyond its cell's neighbours are not looked for.)
void SpatialHash::build(const std::vector<Box>& boxes, double cell) {
  double largest = 0.0;
  for (const Box& b : boxes) largest = std::max(largest, (b.hi - b.lo).maxCoeff());
  cell = std::max(cell, std::min(8.0 * cell, largest * (1.0 + 1e-9)));
  inv_cell_ = 1.0 / cell;
  const std::size_t n = boxes.size();
  const std::size_t buckets = std::max<std::size_t>(64, 2 * n);
  start_.assign(buckets + 1, 0);
  entries_.resize(n);
  fill_.resize(n);
  for (std::size_t item = 0; item < n; ++item) {
    const std::int64_t c = key(boxes[item].lo);
    entries_[item] = {c, std::int32_t(item)};
    fill_[item] = std::int32_t(bucket(c));
    ++start_[std::size_t(fill_[item]) + 1];
  }
  for (std::size_t b = 0; b < buckets; ++b) start_[b + 1] += start_[b];
  sorted_.resize(n);  // counting sort by bucket, stable: items stay in order
  next_.assign(start_.begin(), start_.end() - 1);
  for (std::size_t k = 0; k < n; ++k)
    sorted_[std::size_t(next_[std::size_t(fill_[k])]++)] = entries_[k];
  entries_.swap(sorted_);
}

template <class F>
void SpatialHash::for_each_near(const Box& box, F f) const {
  const std::int64_t lo[3] = {cell_of(box.lo.x()) - 1, cell_of(box.lo.y()) - 1,
                              cell_of(box.lo.z()) - 1};
  const std::int64_t hi[3] = {cell_of(box.hi.x()), cell_of(box.hi.y()), cell_of(box.hi.z())};
  for (std::int64_t x = lo[0]; x <= hi[0]; ++x)
    for (std::int64_t y = lo[1]; y <= hi[1]; ++y)
      for (std::int64_t z = lo[2]; z <= hi[2]; ++z) {
        const std::int64_t c = key(x, y, z);
        const std::size_t b = bucket(c);
        for (std::int32_t k = start_[b]; k < start_[b + 1]; ++k)
          if (entries_[std::size_t(k)].key == c) f(entries_[std::size_t(k)].item);
      }
}

template <class F>
void SpatialHash::for_each_at(const Vec3& p, F f) const {
  for_each_near(Box{p, p}, f);
}

template <class F>
void SpatialHash::for_each_overlap(const std::vector<Box>& boxes, std::size_t begin,
                                   std::size_t end, F f) const {
  for (std::size_t i = begin; i < end; ++i) {
    const Box& a = boxes[i];
    for_each_near(a, [&](std::int32_t j) {
      if (std::size_t(j) > i && overlap(a, boxes[std::size_t(j)])) f(std::int32_t(i), j);
    });
  }
}

// ---- intersections -------------------------------------------------------------------------

std::size_t count_self_intersections(const Model& model, const State& state) {
  const std::size_t nt = model.triangles.size() / 3;
  if (nt < 2) return 0;
  std::vector<Box> boxes(nt);
  for (std::size_t t = 0; t < nt; ++t) boxes[t] = triangle_box(state, &model.triangles[3 * t], 0.0);
  SpatialHash hash;
  hash.build(boxes, mean_edge(model, state));
  // In fixed chunks of triangles on the threads; the counts add up to the same integer.
  constexpr std::ptrdiff_t kParts = 64;
  std::size_t total = 0;
#pragma omp parallel for schedule(dynamic) reduction(+ : total) if (nt > 4096)
  for (std::ptrdiff_t part = 0; part < kParts; ++part) {
    std::size_t count = 0;
    hash.for_each_overlap(boxes, std::size_t(part) * nt / kParts,
                          std::size_t(part + 1) * nt / kParts, [&](std::int32_t t, std::int32_t u) {
                            const std::int32_t* a = &model.triangles[3 * std::size_t(t)];
                            const std::int32_t* b = &model.triangles[3 * std::size_t(u)];
                            for (int i = 0; i < 3; ++i)
                              for (int j = 0; j < 3; ++j)
                                if (a[i] == b[j]) return;  // neighbours touch by construction
                            const Vec3 p[3] = {at(state, a[0]), at(state, a[1]), at(state, a[2])};
                            const Vec3 q[3] = {at(state, b[0]), at(state, b[1]), at(state, b[2])};
                            for (int i = 0; i < 3; ++i)
                              if (segment_crosses(p[i], p[(i + 1) % 3], q[0], q[1], q[2]) ||
                                  segment_crosses(q[i], q[(i + 1) % 3], p[0], p[1], p[2])) {
                                ++count;
                                return;
                              }
                          });
    total += count;
  }
  return total;
}

// ---- contact ---------------------------------------------------------------------------------

SelfCollision::SelfCollision(const Model& model, const CollisionSettings& settings)
    : settings_(settings), reach_(2.0 * settings.self_thickness) {
  topology_changed(model);
}

void SelfCollision::topology_changed(const Model& model) {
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
  build_tree(model);
  built_x_.clear();  // rebuild the candidates at the next step
}

// Top down on the rest shape: each node's triangles split at the median of their centroids
// along the longest side of the centroids' box, so that nodes are compact patches of cloth.
void SelfCollision::build_tree(const Model& m) {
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
  // Border vertices: those of the node's triangles that fewer of the node's triangles hold than
  // the whole mesh does.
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
bool SelfCollision::touching(const Node& a, const Node& b) const {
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
namespace {

constexpr double kPi = 3.14159265358979323846;
// Edge-edge pairs act once nearer than this share of the thickness. Between two layers lying on
// each other the vertex-triangle pairs already hold the thickness, and the edges found a hair
// inside it need no push once those have acted (in `fold`, of about 2 800 such pairs a step,
// 90 moved).
constexpr double kEdgeNear = 0.9;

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

// Boxes and normal cones from the current positions, leaves first (children come after their
// parent in nodes_).
void SelfCollision::refit(const Model& m, const State& s) {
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
  // A vertex is unsafe when a triangle around it is thin, or when the triangles around it turn
  // through more than the flat cone (a crease there): a patch holding one of its triangles may
  // meet itself around that crease, outside the patch.
  const std::size_t np = s.x.size();
  fan_.assign(np, Vec3::Zero());
  unsafe_.assign(np, 0);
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
  for (std::size_t i = nodes_.size(); i-- > 0;) {
    Node& node = nodes_[i];
    if (node.right < 0) {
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
        continue;
      }
      node.axis = sum / len;
      double lowest = 1.0;
      for (std::int32_t k = node.first; k < node.first + node.count; ++k)
        lowest =
            std::min(lowest, node.axis.dot(tri_normal_[std::size_t(tree_tris_[std::size_t(k)])]));
      node.half = std::acos(std::clamp(lowest, -1.0, 1.0));
      continue;
    }
    const Node& l = nodes_[i + 1];
    const Node& r = nodes_[std::size_t(node.right)];
    node.box = {l.box.lo.cwiseMin(r.box.lo), l.box.hi.cwiseMax(r.box.hi)};
    merge_cones(l.axis, l.half, r.axis, r.half, node.axis, node.half);
  }
}

// Whether no pair between the two nodes can be within the reach: their boxes are apart, or
// they are joined and their normals together stay within the flat cone (one height field).
bool SelfCollision::apart(const Node& a, const Node& b) const {
  return !overlap(a.box, b.box) ||
         (cones_within(a.axis, a.half, b.axis, b.half, kFlatCone) && touching(a, b));
}

// The top of the walk, serial: the pieces of at most kTask triangles a side it ends in become
// tasks (b < 0: node a against itself), in a fixed order.
void SelfCollision::plan(std::int32_t a, std::int32_t b) {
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

void SelfCollision::self_test(const Model& m, const State& s, std::int32_t i, Found& out) const {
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

void SelfCollision::pair_test(const Model& m, const State& s, std::int32_t a, std::int32_t b,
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
void SelfCollision::triangle_pair(const Model& m, const State& s, std::int32_t ta, std::int32_t tb,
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

void SelfCollision::vertex_candidate(const Model& m, const State& s, std::int32_t p, std::int32_t t,
                                     Found& out) const {
  const std::int32_t* v = &m.triangles[3 * std::size_t(t)];
  if (v[0] == p || v[1] == p || v[2] == p) return;
  const Vec3 x = at(s, p);
  const Box& b = tri_box_[std::size_t(t)];  // grown by half the reach already
  if (box_gap(x, x, b.lo, b.hi) > 0.5 * reach_) return;
  int feature = 0;
  const Vec3 q = closest_on_triangle(x, at(s, v[0]), at(s, v[1]), at(s, v[2]), feature);
  if ((x - q).squaredNorm() >= reach_ * reach_) return;
  // Pairs nearer than the thickness at rest are neighbours, not contacts.
  const double h = settings_.self_thickness;
  const Vec3 r = rest(m, p);
  if ((r - closest_on_triangle(r, rest(m, v[0]), rest(m, v[1]), rest(m, v[2]), feature))
          .squaredNorm() < h * h)
    return;
  out.vt.push_back(p);
  out.vt.push_back(t);
}

void SelfCollision::edge_candidate(const Model& m, const State& s, std::int32_t e, std::int32_t f,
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
  const double h = settings_.self_thickness;
  closest_segments(rest(m, a), rest(m, b), rest(m, c), rest(m, d), u, w);
  if ((rest(m, a) + u * (rest(m, b) - rest(m, a)) - rest(m, c) - w * (rest(m, d) - rest(m, c)))
          .squaredNorm() < h * h)
    return;
  out.ee.push_back(e);
  out.ee.push_back(f);
}

// Every vertex-triangle and edge-edge pair within the reach, from a walk of the refitted tree:
// its top serial, the tasks it ends in on the threads, each into its own lists, joined in task
// order (the same list for any thread count).
void SelfCollision::rebuild(const Model& m, const State& s) {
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

// Moves the pair's particles (idx, with barycentric weights w: positive on one side, negative
// on the other) so that their gap along n grows by `depth`, weighted by inverse mass, and
// stops their approach along n; Coulomb friction on the relative sliding velocity is capped
// by the impulse (Bridson et al. 2002, section 7.2).
void SelfCollision::apply(State& s, const std::int32_t* idx, const double* w, int count,
                          const Vec3& n, double depth) {
  double denom = 0.0;
  for (int k = 0; k < count; ++k) denom += w[k] * w[k] * s.inv_mass[idx[k]];
  if (!(denom > 0.0)) return;
  for (int k = 0; k < count; ++k)
    if (!mark_[std::size_t(idx[k])]) mark_[std::size_t(idx[k])] = 1, touched_.push_back(idx[k]);
  const double lambda = depth / denom;
  Vec3 vrel = Vec3::Zero();
  for (int k = 0; k < count; ++k) {
    const std::int32_t i = idx[k];
    const double move = lambda * w[k] * s.inv_mass[i];
    s.x[i] += move * n.x(), s.y[i] += move * n.y(), s.z[i] += move * n.z();
    vrel += w[k] * Vec3(s.vx[i], s.vy[i], s.vz[i]);
  }
  const double vn = vrel.dot(n);
  const double dvn = std::max(0.0, -vn);  // stop the approach (inelastic)
  const Vec3 vt = vrel - vn * n;
  const double vt_len = vt.norm();
  Vec3 dv = dvn * n;
  if (vt_len > 0.0) {
    if (vt_len <= settings_.self_static_friction * dvn)
      dv -= vt;
    else
      dv -= std::min(1.0, settings_.self_friction * dvn / vt_len) * vt;
  }
  if (dv.squaredNorm() == 0.0) return;
  for (int k = 0; k < count; ++k) {
    const std::int32_t i = idx[k];
    const double share = w[k] * s.inv_mass[i] / denom;
    s.vx[i] += share * dv.x(), s.vy[i] += share * dv.y(), s.vz[i] += share * dv.z();
  }
}

double SelfCollision::vertex_triangle(const Model& m, State& s, std::int32_t p, std::int32_t t,
                                      const std::vector<double>& px, const std::vector<double>& py,
                                      const std::vector<double>& pz, double& side) {
  const std::int32_t* v = &m.triangles[3 * std::size_t(t)];
  const Vec3 x = at(s, p), a = at(s, v[0]), b = at(s, v[1]), c = at(s, v[2]);
  const double h = settings_.self_thickness;
  // The triangle's box grown by the thickness first.
  if (box_gap(x, x, a.cwiseMin(b).cwiseMin(c), a.cwiseMax(b).cwiseMax(c)) >= h) return -1.0;
  int feature = 0;
  Vec3 wts;
  const Vec3 q = closest_on_triangle(x, a, b, c, feature, wts);
  Vec3 d = x - q;
  double dist = d.norm();
  if (dist >= h) return -1.0;
  Vec3 normal = (b - a).cross(c - a);
  const double area2 = normal.norm();
  if (!(area2 > 0.0)) return -1.0;
  normal /= area2;
  if (side == 0.0) {  // the side the vertex was on at the start of the step: found once a step
    const Vec3 a0 = at(px, py, pz, v[0]), b0 = at(px, py, pz, v[1]), c0 = at(px, py, pz, v[2]);
    const Vec3 x0 = at(px, py, pz, p);
    const Vec3 q0 = closest_on_triangle(x0, a0, b0, c0, feature);
    side = (x0 - q0).dot((b0 - a0).cross(c0 - a0)) >= 0.0 ? 1.0 : -1.0;
  }
  Vec3 n;
  if (d.dot(normal) * side >= 0.0 && dist > 1e-12) {
    n = d / dist;
  } else {  // crossed within the step (or on the plane): back to its side
    n = side * normal;
    dist = d.dot(n);
  }
  const std::int32_t idx[4] = {p, v[0], v[1], v[2]};
  const double w[4] = {1.0, -wts.x(), -wts.y(), -wts.z()};
  apply(s, idx, w, 4, n, h - dist);
  return h - dist;
}

double SelfCollision::edge_edge(State& s, std::int32_t e, std::int32_t f,
                                const std::vector<double>& px, const std::vector<double>& py,
                                const std::vector<double>& pz) {
  const std::int32_t i0 = edges_[2 * std::size_t(e)], i1 = edges_[2 * std::size_t(e) + 1];
  const std::int32_t j0 = edges_[2 * std::size_t(f)], j1 = edges_[2 * std::size_t(f) + 1];
  const Vec3 a = at(s, i0), b = at(s, i1), c = at(s, j0), d = at(s, j1);
  const double h = settings_.self_thickness;
  // Boxes first: edges whose boxes are the thickness apart along an axis are not within it.
  if (box_gap(a.cwiseMin(b), a.cwiseMax(b), c.cwiseMin(d), c.cwiseMax(d)) >= h) return -1.0;
  double u = 0.0, w = 0.0;
  closest_segments(a, b, c, d, u, w);
  if (u <= 0.0 || u >= 1.0 || w <= 0.0 || w >= 1.0) return -1.0;  // a vertex-triangle pair's
  const Vec3 gap = (a + u * (b - a)) - (c + w * (d - c));
  double dist = gap.norm();
  if (dist >= h) return -1.0;
  const Vec3 a0 = at(px, py, pz, i0), b0 = at(px, py, pz, i1), c0 = at(px, py, pz, j0),
             d0 = at(px, py, pz, j1);
  const Vec3 gap0 = (a0 + u * (b0 - a0)) - (c0 + w * (d0 - c0));
  Vec3 n;
  if (gap.dot(gap0) > 0.0 && dist > 1e-12) {
    n = gap / dist;
  } else {  // crossed within the step: push back along the start's separation
    const double len0 = gap0.norm();
    if (!(len0 > 1e-12)) return -1.0;
    n = gap0 / len0;
    dist = gap.dot(n);
  }
  const std::int32_t idx[4] = {i0, i1, j0, j1};
  const double wt[4] = {1.0 - u, u, -(1.0 - w), -w};
  apply(s, idx, wt, 4, n, h - dist);
  return h - dist;
}

void SelfCollision::resolve(const Model& m, State& s, const std::vector<double>& px,
                            const std::vector<double>& py, const std::vector<double>& pz,
                            int threads) {
  threads_ = threads > 0 ? threads : omp_get_max_threads();
  // Candidates stay valid while every vertex's displacement since they were found is within
  // half the margin of one common displacement c (the mean): then no two points of the cloth
  // have come nearer each other by more than the margin. (A sheet falling or sliding as a
  // whole keeps its list.)
  bool stale = built_x_.size() != s.x.size();
  const std::size_t n = s.x.size();
  if (!stale) {
    double cx = 0.0, cy = 0.0, cz = 0.0;
    for (std::size_t i = 0; i < n; ++i)
      cx += s.x[i] - built_x_[i], cy += s.y[i] - built_y_[i], cz += s.z[i] - built_z_[i];
    cx /= double(n), cy /= double(n), cz /= double(n);
    const double margin = reach_ - settings_.self_thickness, limit = 0.25 * margin * margin;
    for (std::size_t i = 0; i < n && !stale; ++i) {
      const double dx = s.x[i] - built_x_[i] - cx, dy = s.y[i] - built_y_[i] - cy,
                   dz = s.z[i] - built_z_[i] - cz;
      stale = dx * dx + dy * dy + dz * dz > limit;
    }
  }
  if (stale) rebuild(m, s);
  for (std::int32_t i : touched_) mark_[std::size_t(i)] = 0;
  touched_.clear();
  mark_.resize(n, 0);
  const double h = settings_.self_thickness;
  const std::ptrdiff_t nvt = std::ptrdiff_t(vt_pairs_.size() / 2),
                       nee = std::ptrdiff_t(ee_pairs_.size() / 2);
  near_.resize(std::size_t(nvt + nee));
  if (nvt + nee == 0) return;
  // How far each vertex has travelled since the rebuild, summed step by step (as |dx| + |dy| +
  // |dz|, at least the distance): a pair that was d from the thickness when last looked at
  // cannot be within it before its four vertices have travelled d between them.
  if (stale) {
    travel_.assign(n, 0.0);
    slack_.assign(std::size_t(nvt + nee), -1.0);
    last_x_ = s.x, last_y_ = s.y, last_z_ = s.z;
  }
  for (std::size_t i = 0; i < n; ++i) {
    travel_[i] += std::abs(s.x[i] - last_x_[i]) + std::abs(s.y[i] - last_y_[i]) +
                  std::abs(s.z[i] - last_z_[i]);
    last_x_[i] = s.x[i], last_y_[i] = s.y[i], last_z_[i] = s.z[i];
  }
  // Which candidates are within the thickness now: read-only but for each pair's own slack, so
  // on the threads; then Gauss-Seidel sweeps over those, in list order.
  const double near_edge = kEdgeNear * h;
#pragma omp parallel num_threads(nvt + nee > 1024 ? threads_ : 1)
  {
#pragma omp for schedule(static) nowait
    for (std::ptrdiff_t k = 0; k < nvt; ++k) {
      const std::int32_t p = vt_pairs_[2 * std::size_t(k)];
      const std::int32_t* v = &m.triangles[3 * std::size_t(vt_pairs_[2 * std::size_t(k) + 1])];
      const double moved = travel_[std::size_t(p)] + travel_[std::size_t(v[0])] +
                           travel_[std::size_t(v[1])] + travel_[std::size_t(v[2])];
      if (moved < slack_[std::size_t(k)]) {
        near_[std::size_t(k)] = 0;
        continue;
      }
      const Vec3 x = at(s, p), a = at(s, v[0]), b = at(s, v[1]), c = at(s, v[2]);
      // The triangle's box first: the gap to it along an axis is a lower bound on the distance.
      double dist = box_gap(x, x, a.cwiseMin(b).cwiseMin(c), a.cwiseMax(b).cwiseMax(c));
      if (dist < h) {
        int feature = 0;
        dist = (x - closest_on_triangle(x, a, b, c, feature)).norm();
      }
      near_[std::size_t(k)] = dist < h;
      slack_[std::size_t(k)] = dist < h ? -1.0 : moved + (dist - h);
    }
#pragma omp for schedule(static)
    for (std::ptrdiff_t k = nvt; k < nvt + nee; ++k) {
      const std::size_t j = 2 * std::size_t(k - nvt);
      const std::int32_t* e = &edges_[2 * std::size_t(ee_pairs_[j])];
      const std::int32_t* f = &edges_[2 * std::size_t(ee_pairs_[j + 1])];
      const double moved = travel_[std::size_t(e[0])] + travel_[std::size_t(e[1])] +
                           travel_[std::size_t(f[0])] + travel_[std::size_t(f[1])];
      if (moved < slack_[std::size_t(k)]) {
        near_[std::size_t(k)] = 0;
        continue;
      }
      const Vec3 a = at(s, e[0]), b = at(s, e[1]), c = at(s, f[0]), d = at(s, f[1]);
      double dist = box_gap(a.cwiseMin(b), a.cwiseMax(b), c.cwiseMin(d), c.cwiseMax(d));
      bool at_end = false;
      if (dist < near_edge) {
        double u = 0.0, w = 0.0;
        closest_segments(a, b, c, d, u, w);
        dist = (a + u * (b - a) - c - w * (d - c)).norm();
        // Nearest at an end of either edge: that end vertex is as near a triangle holding the
        // other edge, a vertex-triangle pair that acts for it.
        at_end = u <= 0.0 || u >= 1.0 || w <= 0.0 || w >= 1.0;
      }
      near_[std::size_t(k)] = dist < near_edge && !at_end;
      slack_[std::size_t(k)] = dist < near_edge ? -1.0 : moved + (dist - near_edge);
    }
  }
  vt_active_.clear();
  ee_active_.clear();
  for (std::ptrdiff_t k = 0; k < nvt; ++k) {
    if (!near_[std::size_t(k)]) continue;
    double side = 0.0;
    if (vertex_triangle(m, s, vt_pairs_[2 * std::size_t(k)], vt_pairs_[2 * std::size_t(k) + 1], px,
                        py, pz, side) >= 0.0)
      vt_active_.push_back({2 * std::size_t(k), side});
  }
  for (std::ptrdiff_t k = 0; k < nee; ++k)
    if (near_[std::size_t(nvt + k)] &&
        edge_edge(s, ee_pairs_[2 * std::size_t(k)], ee_pairs_[2 * std::size_t(k) + 1], px, py,
                  pz) >= 0.0)
      ee_active_.push_back(2 * std::size_t(k));
  // Further sweeps while some pair is still deeper than a thousandth of the thickness.
  const double settled = 1e-3 * h;
  for (int sweep = 1; sweep < settings_.self_iterations; ++sweep) {
    bool any = false;
    for (VtActive& a : vt_active_)
      any |=
          vertex_triangle(m, s, vt_pairs_[a.k], vt_pairs_[a.k + 1], px, py, pz, a.side) > settled;
    for (std::size_t k : ee_active_)
      any |= edge_edge(s, ee_pairs_[k], ee_pairs_[k + 1], px, py, pz) > settled;
    if (!any) break;
  }
}

}  // namespace drape::detail
