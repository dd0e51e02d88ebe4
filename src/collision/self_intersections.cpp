// The exact count of intersecting triangle pairs, for the statistics: an independent check on
// the contact response (self.cpp), so it shares nothing with the candidate search but the box
// and point helpers. Candidate triangle pairs come from a spatial hash of their boxes (Teschner
// et al. 2003); a pair intersects when an edge of one crosses the other (orientation tests).
#include "collision/self_intersections.h"

#include <omp.h>
#include <algorithm>
#include <cmath>

namespace drape::detail {

namespace {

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

double mean_edge(const Model& m, const State& s) {
  double sum = 0.0;
  const std::size_t n = m.triangles.size();
  for (std::size_t k = 0; k < n; ++k)
    sum += (at(s, m.triangles[k]) - at(s, m.triangles[k % 3 == 2 ? k - 2 : k + 1])).norm();
  return n > 0 ? sum / double(n) : 0.01;
}

// Whether triangles t and u intersect: they share no vertex (neighbours touch by construction)
// and an edge of one crosses the other.
bool triangles_cross(const Model& m, const State& s, std::int32_t t, std::int32_t u) {
  const std::int32_t* a = &m.triangles[3 * std::size_t(t)];
  const std::int32_t* b = &m.triangles[3 * std::size_t(u)];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      if (a[i] == b[j]) return false;
  const Vec3 p[3] = {at(s, a[0]), at(s, a[1]), at(s, a[2])};
  const Vec3 q[3] = {at(s, b[0]), at(s, b[1]), at(s, b[2])};
  for (int i = 0; i < 3; ++i)
    if (segment_crosses(p[i], p[(i + 1) % 3], q[0], q[1], q[2]) ||
        segment_crosses(q[i], q[(i + 1) % 3], p[0], p[1], p[2]))
      return true;
  return false;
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
                            if (triangles_cross(model, state, t, u)) ++count;
                          });
    total += count;
  }
  return total;
}

}  // namespace drape::detail
