// Self-collision: candidates from a spatial hash, kept while no vertex has moved more than half
// the search margin since they were found (so no pair outside the list can have come within the
// thickness); each step, Gauss-Seidel sweeps over the candidates that are within the thickness.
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

// Barycentric weights of q (a point of triangle abc).
Vec3 barycentric(const Vec3& q, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 v0 = b - a, v1 = c - a, v2 = q - a;
  const double d00 = v0.dot(v0), d01 = v0.dot(v1), d11 = v1.dot(v1), d20 = v2.dot(v0),
               d21 = v2.dot(v1);
  const double den = d00 * d11 - d01 * d01;
  if (!(den > 0.0)) return {1.0, 0.0, 0.0};
  const double v = (d11 * d20 - d01 * d21) / den, w = (d00 * d21 - d01 * d20) / den;
  return {1.0 - v - w, v, w};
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
  std::map<std::pair<std::int32_t, std::int32_t>, int> seen;
  edges_.clear();
  for (std::size_t k = 0; k < model.triangles.size(); ++k) {
    const std::int32_t a = model.triangles[k], b = model.triangles[k % 3 == 2 ? k - 2 : k + 1];
    if (seen.emplace(std::pair{std::min(a, b), std::max(a, b)}, 0).second) {
      edges_.push_back(std::min(a, b));
      edges_.push_back(std::max(a, b));
    }
  }
  built_x_.clear();  // rebuild the candidates at the next step
}

// Candidates are found in fixed chunks (of vertices, of edges) on the OpenMP threads, each into
// its own list, and joined in chunk order: the same list for any thread count.
void SelfCollision::rebuild(const Model& m, const State& s) {
  ++rebuilds_;
  built_x_ = s.x, built_y_ = s.y, built_z_ = s.z;
  const double h = settings_.self_thickness, cell = mean_edge(m, s) + reach_;
  const std::size_t nt = m.triangles.size() / 3;
  chunks_.resize(kChunks);
  // Vertex-triangle: triangles entered by their boxes grown by the reach, vertices looked up.
  boxes_.resize(nt);
  for (std::size_t t = 0; t < nt; ++t) boxes_[t] = triangle_box(s, &m.triangles[3 * t], reach_);
  hash_.build(boxes_, cell);
  const std::ptrdiff_t np = std::ptrdiff_t(s.x.size());
#pragma omp parallel for schedule(dynamic) num_threads(threads_)
  for (std::ptrdiff_t chunk = 0; chunk < std::ptrdiff_t(kChunks); ++chunk) {
    std::vector<std::int32_t>& out = chunks_[std::size_t(chunk)];
    out.clear();
    for (std::ptrdiff_t p = chunk * np / std::ptrdiff_t(kChunks);
         p < (chunk + 1) * np / std::ptrdiff_t(kChunks); ++p) {
      const Vec3 x = at(s, std::int32_t(p));
      hash_.for_each_at(x, [&](std::int32_t t) {
        const std::int32_t* v = &m.triangles[3 * std::size_t(t)];
        if (v[0] == p || v[1] == p || v[2] == p) return;
        const Box& b = boxes_[std::size_t(t)];
        if ((x.array() < b.lo.array()).any() || (x.array() > b.hi.array()).any()) return;
        int feature = 0;
        const Vec3 q = closest_on_triangle(x, at(s, v[0]), at(s, v[1]), at(s, v[2]), feature);
        if ((x - q).squaredNorm() >= reach_ * reach_) return;
        // Pairs nearer than the thickness at rest are neighbours, not contacts.
        const Vec3 r = rest(m, std::int32_t(p));
        if ((r - closest_on_triangle(r, rest(m, v[0]), rest(m, v[1]), rest(m, v[2]), feature))
                .squaredNorm() < h * h)
          return;
        out.push_back(std::int32_t(p));
        out.push_back(t);
      });
    }
  }
  vt_pairs_.clear();
  for (const auto& c : chunks_) vt_pairs_.insert(vt_pairs_.end(), c.begin(), c.end());
  // Edge-edge: edges' boxes grown by half the reach, overlapping pairs.
  const std::size_t ne = edges_.size() / 2;
  boxes_.resize(ne);
  for (std::size_t e = 0; e < ne; ++e) {
    const Vec3 a = at(s, edges_[2 * e]), b = at(s, edges_[2 * e + 1]);
    boxes_[e] = {a.cwiseMin(b) - Vec3::Constant(0.5 * reach_),
                 a.cwiseMax(b) + Vec3::Constant(0.5 * reach_)};
  }
  hash_.build(boxes_, cell);
#pragma omp parallel for schedule(dynamic) num_threads(threads_)
  for (std::ptrdiff_t chunk = 0; chunk < std::ptrdiff_t(kChunks); ++chunk) {
    std::vector<std::int32_t>& out = chunks_[std::size_t(chunk)];
    out.clear();
    const std::size_t begin = std::size_t(chunk) * ne / kChunks,
                      end = std::size_t(chunk + 1) * ne / kChunks;
    hash_.for_each_overlap(boxes_, begin, end, [&](std::int32_t e, std::int32_t f) {
      const std::int32_t a = edges_[2 * std::size_t(e)], b = edges_[2 * std::size_t(e) + 1];
      const std::int32_t c = edges_[2 * std::size_t(f)], d = edges_[2 * std::size_t(f) + 1];
      if (a == c || a == d || b == c || b == d) return;
      double u = 0.0, w = 0.0;
      closest_segments(at(s, a), at(s, b), at(s, c), at(s, d), u, w);
      if ((at(s, a) + u * (at(s, b) - at(s, a)) - at(s, c) - w * (at(s, d) - at(s, c)))
              .squaredNorm() >= reach_ * reach_)
        return;
      closest_segments(rest(m, a), rest(m, b), rest(m, c), rest(m, d), u, w);
      if ((rest(m, a) + u * (rest(m, b) - rest(m, a)) - rest(m, c) - w * (rest(m, d) - rest(m, c)))
              .squaredNorm() < h * h)
        return;
      out.push_back(e);
      out.push_back(f);
    });
  }
  ee_pairs_.clear();
  for (const auto& c : chunks_) ee_pairs_.insert(ee_pairs_.end(), c.begin(), c.end());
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

bool SelfCollision::vertex_triangle(const Model& m, State& s, std::int32_t p, std::int32_t t,
                                    const std::vector<double>& px, const std::vector<double>& py,
                                    const std::vector<double>& pz) {
  const std::int32_t* v = &m.triangles[3 * std::size_t(t)];
  const Vec3 x = at(s, p), a = at(s, v[0]), b = at(s, v[1]), c = at(s, v[2]);
  int feature = 0;
  const Vec3 q = closest_on_triangle(x, a, b, c, feature);
  const double h = settings_.self_thickness;
  Vec3 d = x - q;
  double dist = d.norm();
  if (dist >= h) return false;
  // The side the vertex was on at the start of the step decides the direction to push.
  const Vec3 a0 = at(px, py, pz, v[0]), b0 = at(px, py, pz, v[1]), c0 = at(px, py, pz, v[2]);
  const Vec3 x0 = at(px, py, pz, p);
  const Vec3 q0 = closest_on_triangle(x0, a0, b0, c0, feature);
  Vec3 normal = (b - a).cross(c - a);
  const double area2 = normal.norm();
  if (!(area2 > 0.0)) return false;
  normal /= area2;
  const double side = (x0 - q0).dot((b0 - a0).cross(c0 - a0)) >= 0.0 ? 1.0 : -1.0;
  Vec3 n;
  if (d.dot(normal) * side >= 0.0 && dist > 1e-12) {
    n = d / dist;
  } else {  // crossed within the step (or on the plane): back to its side
    n = side * normal;
    dist = d.dot(n);
  }
  const Vec3 wts = barycentric(q, a, b, c);
  const std::int32_t idx[4] = {p, v[0], v[1], v[2]};
  const double w[4] = {1.0, -wts.x(), -wts.y(), -wts.z()};
  apply(s, idx, w, 4, n, h - dist);
  return true;
}

bool SelfCollision::edge_edge(State& s, std::int32_t e, std::int32_t f,
                              const std::vector<double>& px, const std::vector<double>& py,
                              const std::vector<double>& pz) {
  const std::int32_t i0 = edges_[2 * std::size_t(e)], i1 = edges_[2 * std::size_t(e) + 1];
  const std::int32_t j0 = edges_[2 * std::size_t(f)], j1 = edges_[2 * std::size_t(f) + 1];
  const Vec3 a = at(s, i0), b = at(s, i1), c = at(s, j0), d = at(s, j1);
  double u = 0.0, w = 0.0;
  closest_segments(a, b, c, d, u, w);
  const Vec3 gap = (a + u * (b - a)) - (c + w * (d - c));
  double dist = gap.norm();
  const double h = settings_.self_thickness;
  if (dist >= h) return false;
  const Vec3 a0 = at(px, py, pz, i0), b0 = at(px, py, pz, i1), c0 = at(px, py, pz, j0),
             d0 = at(px, py, pz, j1);
  const Vec3 gap0 = (a0 + u * (b0 - a0)) - (c0 + w * (d0 - c0));
  Vec3 n;
  if (gap.dot(gap0) > 0.0 && dist > 1e-12) {
    n = gap / dist;
  } else {  // crossed within the step: push back along the start's separation
    const double len0 = gap0.norm();
    if (!(len0 > 1e-12)) return false;
    n = gap0 / len0;
    dist = gap.dot(n);
  }
  const std::int32_t idx[4] = {i0, i1, j0, j1};
  const double wt[4] = {1.0 - u, u, -(1.0 - w), -w};
  apply(s, idx, wt, 4, n, h - dist);
  return true;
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
  // Which candidates are within the thickness now: read-only, so on the threads; then
  // Gauss-Seidel sweeps over those, in list order.
  const double h = settings_.self_thickness;
  const std::ptrdiff_t nvt = std::ptrdiff_t(vt_pairs_.size() / 2),
                       nee = std::ptrdiff_t(ee_pairs_.size() / 2);
  near_.resize(std::size_t(nvt + nee));
#pragma omp parallel for schedule(static) num_threads(threads_) if (nvt + nee > 4096)
  for (std::ptrdiff_t k = 0; k < nvt + nee; ++k) {
    if (k < nvt) {
      const std::int32_t p = vt_pairs_[2 * std::size_t(k)];
      const std::int32_t* v = &m.triangles[3 * std::size_t(vt_pairs_[2 * std::size_t(k) + 1])];
      int feature = 0;
      const Vec3 x = at(s, p), a = at(s, v[0]), b = at(s, v[1]), c = at(s, v[2]);
      // The triangle's box grown by the thickness first.
      if (((x.array() + h) < a.array().min(b.array()).min(c.array())).any() ||
          ((x.array() - h) > a.array().max(b.array()).max(c.array())).any()) {
        near_[std::size_t(k)] = 0;
        continue;
      }
      near_[std::size_t(k)] = (x - closest_on_triangle(x, a, b, c, feature)).squaredNorm() < h * h;
      continue;
    }
    const std::size_t j = 2 * std::size_t(k - nvt);
    const std::int32_t e = ee_pairs_[j], f = ee_pairs_[j + 1];
    const Vec3 a = at(s, edges_[2 * std::size_t(e)]), b = at(s, edges_[2 * std::size_t(e) + 1]);
    const Vec3 c = at(s, edges_[2 * std::size_t(f)]), d = at(s, edges_[2 * std::size_t(f) + 1]);
    // Boxes first: edges whose boxes are further apart than the thickness are not within it.
    if (((a.array().min(b.array()) - h) > c.array().max(d.array())).any() ||
        ((c.array().min(d.array()) - h) > a.array().max(b.array())).any()) {
      near_[std::size_t(k)] = 0;
      continue;
    }
    double u = 0.0, w = 0.0;
    closest_segments(a, b, c, d, u, w);
    near_[std::size_t(k)] = (a + u * (b - a) - c - w * (d - c)).squaredNorm() < h * h;
  }
  vt_active_.clear();
  ee_active_.clear();
  for (std::ptrdiff_t k = 0; k < nvt; ++k)
    if (near_[std::size_t(k)] && vertex_triangle(m, s, vt_pairs_[2 * std::size_t(k)],
                                                 vt_pairs_[2 * std::size_t(k) + 1], px, py, pz))
      vt_active_.push_back(2 * std::size_t(k));
  for (std::ptrdiff_t k = 0; k < nee; ++k)
    if (near_[std::size_t(nvt + k)] &&
        edge_edge(s, ee_pairs_[2 * std::size_t(k)], ee_pairs_[2 * std::size_t(k) + 1], px, py, pz))
      ee_active_.push_back(2 * std::size_t(k));
  for (int sweep = 1; sweep < settings_.self_iterations; ++sweep) {
    bool any = false;
    for (std::size_t k : vt_active_)
      any |= vertex_triangle(m, s, vt_pairs_[k], vt_pairs_[k + 1], px, py, pz);
    for (std::size_t k : ee_active_)
      any |= edge_edge(s, ee_pairs_[k], ee_pairs_[k + 1], px, py, pz);
    if (!any) break;
  }
}

}  // namespace drape::detail
