// Self-collision's response, each step: the candidates (self_candidates.cpp) that are within
// the thickness now, found on the threads (a pair is skipped until its vertices have travelled
// its slack), then serial Gauss-Seidel sweeps over them, in list order, that push each pair
// apart along the side it was on at the start of the step and stop its approach (Bridson,
// Fedkiw & Anderson 2002, section 7).
#include "collision/self.h"

#include "collision/collider.h"

#include <omp.h>
#include <algorithm>
#include <cmath>

namespace drape::detail {

namespace {

// Edge-edge pairs act once nearer than this share of the thickness. Between two layers lying on
// each other the vertex-triangle pairs already hold the thickness, and the edges found a hair
// inside it need no push once those have acted (in `fold`, of about 2 800 such pairs a step,
// 90 moved).
constexpr double kEdgeNear = 0.9;

}  // namespace

SelfCollision::SelfCollision(const Model& model, const CollisionSettings& settings)
    : settings_(settings), candidates_(model, settings) {}

void SelfCollision::topology_changed(const Model& model) {
  candidates_.topology_changed(model);
}

void SelfCollision::resolve(const Model& m, State& s, const std::vector<double>& px,
                            const std::vector<double>& py, const std::vector<double>& pz,
                            int threads) {
  threads_ = threads > 0 ? threads : omp_get_max_threads();
  const bool stale = candidates_.stale(s);
  if (stale) candidates_.rebuild(m, s, threads_);
  clear_touched(s.x.size());
  const std::size_t pairs = candidate_pairs();
  near_.resize(pairs);
  if (pairs == 0) return;
  add_travel(s, stale);
  find_near(m, s);
  const Positions start{px.data(), py.data(), pz.data()};
  first_sweep(m, s, start);
  settle(m, s, start);
}

void SelfCollision::clear_touched(std::size_t particles) {
  for (std::int32_t i : touched_) mark_[std::size_t(i)] = 0;
  touched_.clear();
  mark_.resize(particles, 0);
}

// How far each vertex has travelled since the rebuild, summed step by step (as |dx| + |dy| +
// |dz|, at least the distance): a pair that was d from the thickness when last looked at
// cannot be within it before its four vertices have travelled d between them.
void SelfCollision::add_travel(const State& s, bool rebuilt) {
  const std::size_t n = s.x.size();
  if (rebuilt) {
    travel_.assign(n, 0.0);
    slack_.assign(near_.size(), -1.0);
    last_x_ = s.x, last_y_ = s.y, last_z_ = s.z;
  }
  for (std::size_t i = 0; i < n; ++i) {
    travel_[i] += std::abs(s.x[i] - last_x_[i]) + std::abs(s.y[i] - last_y_[i]) +
                  std::abs(s.z[i] - last_z_[i]);
    last_x_[i] = s.x[i], last_y_[i] = s.y[i], last_z_[i] = s.z[i];
  }
}

// Which candidates are within the thickness now: read-only but for each pair's own slack, so
// on the threads. Vertex-triangle pairs come first in near_ and slack_, then edge-edge pairs.
void SelfCollision::find_near(const Model& m, const State& s) {
  const std::ptrdiff_t nvt = std::ptrdiff_t(candidates_.vertex_triangle().size() / 2),
                       nee = std::ptrdiff_t(candidates_.edge_edge().size() / 2);
#pragma omp parallel num_threads(nvt + nee > 1024 ? threads_ : 1)
  {
#pragma omp for schedule(static) nowait
    for (std::ptrdiff_t k = 0; k < nvt; ++k) near_vertex_triangle(m, s, std::size_t(k));
#pragma omp for schedule(static)
    for (std::ptrdiff_t k = nvt; k < nvt + nee; ++k) near_edge_edge(s, std::size_t(k));
  }
}

void SelfCollision::near_vertex_triangle(const Model& m, const State& s, std::size_t k) {
  const std::vector<std::int32_t>& vt = candidates_.vertex_triangle();
  const double h = settings_.self_thickness;
  const std::int32_t p = vt[2 * k];
  const std::int32_t* v = &m.triangles[3 * std::size_t(vt[2 * k + 1])];
  const double moved = travel_[std::size_t(p)] + travel_[std::size_t(v[0])] +
                       travel_[std::size_t(v[1])] + travel_[std::size_t(v[2])];
  if (moved < slack_[k]) {
    near_[k] = 0;
    return;
  }
  const Vec3 x = at(s, p), a = at(s, v[0]), b = at(s, v[1]), c = at(s, v[2]);
  // The triangle's box first: the gap to it along an axis is a lower bound on the distance.
  double dist = box_gap(x, x, a.cwiseMin(b).cwiseMin(c), a.cwiseMax(b).cwiseMax(c));
  if (dist < h) {
    TriangleFeature feature;
    dist = (x - closest_on_triangle(x, a, b, c, feature)).norm();
  }
  near_[k] = dist < h;
  slack_[k] = dist < h ? -1.0 : moved + (dist - h);
}

// k counts from the first edge-edge pair's place in near_ (after the vertex-triangle pairs).
void SelfCollision::near_edge_edge(const State& s, std::size_t k) {
  const std::vector<std::int32_t>& ee = candidates_.edge_edge();
  const double near_edge = kEdgeNear * settings_.self_thickness;
  const std::size_t j = 2 * (k - candidates_.vertex_triangle().size() / 2);
  const std::int32_t* e = candidates_.edge(ee[j]);
  const std::int32_t* f = candidates_.edge(ee[j + 1]);
  const double moved = travel_[std::size_t(e[0])] + travel_[std::size_t(e[1])] +
                       travel_[std::size_t(f[0])] + travel_[std::size_t(f[1])];
  if (moved < slack_[k]) {
    near_[k] = 0;
    return;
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
  near_[k] = dist < near_edge && !at_end;
  slack_[k] = dist < near_edge ? -1.0 : moved + (dist - near_edge);
}

// The first Gauss-Seidel sweep, over the pairs near now, in list order: those it finds within
// the thickness (and, for vertex-triangle pairs, their start-of-step side) are this step's
// active pairs.
void SelfCollision::first_sweep(const Model& m, State& s, const Positions& start) {
  const std::vector<std::int32_t>& vt = candidates_.vertex_triangle();
  const std::vector<std::int32_t>& ee = candidates_.edge_edge();
  const std::size_t nvt = vt.size() / 2, nee = ee.size() / 2;
  vt_active_.clear();
  ee_active_.clear();
  for (std::size_t k = 0; k < nvt; ++k) {
    if (!near_[k]) continue;
    double side = 0.0;
    if (vertex_triangle(m, s, vt[2 * k], vt[2 * k + 1], start, side) >= 0.0)
      vt_active_.push_back({2 * k, side});
  }
  for (std::size_t k = 0; k < nee; ++k)
    if (near_[nvt + k] && edge_edge(s, ee[2 * k], ee[2 * k + 1], start) >= 0.0)
      ee_active_.push_back(2 * k);
}

// Further sweeps over the active pairs while some pair is still deeper than a thousandth of
// the thickness.
void SelfCollision::settle(const Model& m, State& s, const Positions& start) {
  const std::vector<std::int32_t>& vt = candidates_.vertex_triangle();
  const std::vector<std::int32_t>& ee = candidates_.edge_edge();
  const double settled = 1e-3 * settings_.self_thickness;
  for (int sweep = 1; sweep < settings_.self_iterations; ++sweep) {
    bool any = false;
    for (VtActive& a : vt_active_)
      any |= vertex_triangle(m, s, vt[a.k], vt[a.k + 1], start, a.side) > settled;
    for (std::size_t k : ee_active_) any |= edge_edge(s, ee[k], ee[k + 1], start) > settled;
    if (!any) break;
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
                                      const Positions& start, double& side) {
  const std::int32_t* v = &m.triangles[3 * std::size_t(t)];
  const Vec3 x = at(s, p), a = at(s, v[0]), b = at(s, v[1]), c = at(s, v[2]);
  const double h = settings_.self_thickness;
  // The triangle's box grown by the thickness first.
  if (box_gap(x, x, a.cwiseMin(b).cwiseMin(c), a.cwiseMax(b).cwiseMax(c)) >= h) return -1.0;
  TriangleFeature feature;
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
    const Vec3 a0 = start[v[0]], b0 = start[v[1]], c0 = start[v[2]];
    const Vec3 x0 = start[p];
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

double SelfCollision::edge_edge(State& s, std::int32_t e, std::int32_t f, const Positions& start) {
  const std::int32_t i0 = candidates_.edge(e)[0], i1 = candidates_.edge(e)[1];
  const std::int32_t j0 = candidates_.edge(f)[0], j1 = candidates_.edge(f)[1];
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
  const Vec3 a0 = start[i0], b0 = start[i1], c0 = start[j0], d0 = start[j1];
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
}  // namespace drape::detail
