#include "tearing/progressive.h"

#include <algorithm>
#include <cmath>

namespace drape::detail {

namespace {

Vec3 rest_position(const Model& m, std::int32_t i) {
  return Vec3(m.rest_x[i], m.rest_y[i], m.rest_z[i]);
}

// The direction a crack tip at p grows in: forward, away from the crack that reached it (the sum
// of its cut edges' directions from their far ends); zero where p is no tip.
Vec3 crack_forward(const Model& m, const Splitter& splitter, std::int32_t p) {
  Vec3 forward = Vec3::Zero();
  for (std::int32_t t : splitter.fan(p))
    for (std::size_t slot = 3 * std::size_t(t); slot < 3 * std::size_t(t) + 3; ++slot) {
      const std::int32_t a = m.triangles[slot], b = m.triangles[next_slot(slot)];
      if (splitter.is_cut(slot) && (a == p || b == p))
        forward += rest_position(m, p) - rest_position(m, a == p ? b : a);
    }
  return forward;
}

}  // namespace

ProgressiveTearing::ProgressiveTearing(const Model& m, const Settings& settings)
    : stretch_warp_(settings.material.stretch_warp),
      stretch_weft_(settings.material.stretch_weft),
      shear_(settings.material.shear),
      strength_warp_(settings.tearing.strength_warp),
      strength_weft_(settings.tearing.strength_weft),
      crack_speed_(settings.tearing.crack_speed),
      max_per_step_(settings.tearing.max_per_step),
      threads_(settings.simulation.threads) {
  const std::size_t tris = m.triangles.size() / 3;
  rest_.resize(tris);
  sigma_.assign(3 * tris, 0.0);
  damage_.assign(m.triangles.size(), 0.0);
  sigma1_of_.assign(m.triangles.size(), 0.0);
  stamp_of_.assign(m.triangles.size(), 0);
  const Vec3 warp = settings.cloth.u_axis;
  auto rest = [&m](std::int32_t i) { return Vec3(m.rest_x[i], m.rest_y[i], m.rest_z[i]); };
  for (std::size_t t = 0; t < tris; ++t) {
    const std::int32_t* v = &m.triangles[3 * t];
    const Vec3 x0 = rest(v[0]), d1 = rest(v[1]) - x0, d2 = rest(v[2]) - x0;
    const Vec3 normal = d1.cross(d2).normalized();
    Vec3 e1 = warp - warp.dot(normal) * normal;  // the warp in the triangle's plane
    e1 = e1.squaredNorm() > 1e-12 ? e1.normalized() : d1.normalized();
    const Vec3 e2 = normal.cross(e1);
    const double a = d1.dot(e1), b = d2.dot(e1), c = d1.dot(e2), d = d2.dot(e2);
    const double det = a * d - b * c;
    Rest& r = rest_[t];
    r.inv[0] = d / det, r.inv[1] = -b / det, r.inv[2] = -c / det, r.inv[3] = a / det;
    const Vec3 corner[3] = {x0, rest(v[1]), rest(v[2])};
    for (int e = 0; e < 3; ++e) {
      const Vec3 edge = corner[(e + 1) % 3] - corner[e];
      const double eu = edge.dot(e1), ev = edge.dot(e2), len = std::hypot(eu, ev);
      r.n[e][0] = ev / len, r.n[e][1] = -eu / len;
      r.length[e] = len;
    }
  }
}

void ProgressiveTearing::select(const Model& m, const State& s, const Splitter& splitter, double dt,
                                std::vector<std::int32_t>& slots, std::vector<double>& loads) {
  slots.clear();
  loads.clear();
  compute_stresses(m, s);
  candidates_.clear();
  ++stamp_;
  for (std::size_t p = 0; p < m.particle_count; ++p) {
    if (!splitter.may_grow(std::int32_t(p))) continue;
    Overload o;
    if (!overload_at(splitter, std::int32_t(p), o)) continue;
    const std::size_t best = crack_edge(m, splitter, std::int32_t(p), o);
    if (best == SIZE_MAX || stamp_of_[best] == stamp_)
      continue;  // none, or counted from its other end
    stamp_of_[best] = stamp_;
    grow_damage(splitter, std::int32_t(p), best, o, dt);
  }
  take_most_overloaded(slots, loads);
}

// Each triangle's membrane stress from its deformation gradient (see progressive.h).
void ProgressiveTearing::compute_stresses(const Model& m, const State& s) {
  const std::ptrdiff_t tris = std::ptrdiff_t(rest_.size());
  // Each triangle writes its own stress: no two threads share a slot, any thread count gives
  // the same bits.
#pragma omp parallel for schedule(static) num_threads(threads_) if (std::size_t(tris) > kGrain)
  for (std::ptrdiff_t t = 0; t < tris; ++t) {
    const std::int32_t* v = &m.triangles[3 * std::size_t(t)];
    const Vec3 x0(s.x[v[0]], s.y[v[0]], s.z[v[0]]);
    const Vec3 d1 = Vec3(s.x[v[1]], s.y[v[1]], s.z[v[1]]) - x0,
               d2 = Vec3(s.x[v[2]], s.y[v[2]], s.z[v[2]]) - x0;
    const double* inv = rest_[t].inv;
    const Vec3 fu = d1 * inv[0] + d2 * inv[2], fv = d1 * inv[1] + d2 * inv[3];  // F's columns
    const double euu = 0.5 * (fu.squaredNorm() - 1.0), evv = 0.5 * (fv.squaredNorm() - 1.0),
                 euv = 0.5 * fu.dot(fv);
    sigma_[3 * std::size_t(t)] = stretch_warp_ * euu;
    sigma_[3 * std::size_t(t) + 1] = stretch_weft_ * evv;
    sigma_[3 * std::size_t(t) + 2] = shear_ * 2.0 * euv;
  }
}

// The stress at particle p: its triangles' stresses, weighted by area. False unless its largest
// principal stress passes the strength across its direction.
bool ProgressiveTearing::overload_at(const Splitter& splitter, std::int32_t p,
                                     Overload& out) const {
  double suu = 0.0, svv = 0.0, suv = 0.0, area = 0.0;
  for (std::int32_t t : splitter.fan(p)) {
    const double a = splitter.rest_area(t);
    suu += a * sigma_[3 * std::size_t(t)], svv += a * sigma_[3 * std::size_t(t) + 1];
    suv += a * sigma_[3 * std::size_t(t) + 2], area += a;
  }
  if (!(area > 0.0)) return false;
  suu /= area, svv /= area, suv /= area;
  const double mean = 0.5 * (suu + svv), radius = std::hypot(0.5 * (suu - svv), suv);
  const double sigma1 = mean + radius;
  if (!(sigma1 > 0.0)) return false;
  const double angle = 0.5 * std::atan2(2.0 * suv, suu - svv);
  const double du = std::cos(angle), dv = std::sin(angle);  // sigma_1's direction
  const double ratio = sigma1 / (strength_warp_ * du * du + strength_weft_ * dv * dv);
  if (ratio <= 1.0) return false;
  out = {sigma1, du, dv, ratio};
  return true;
}

// The edge from p that runs most nearly across sigma_1 (its normal within 40 degrees of it): the
// crack grows perpendicular to the largest principal stress, one edge at a time from each tip. A
// border particle whose interior edges all run along sigma_1 (a clamped edge pulled straight)
// starts no crack. Returns the edge's lower slot, or SIZE_MAX for none.
std::size_t ProgressiveTearing::crack_edge(const Model& m, const Splitter& splitter, std::int32_t p,
                                           const Overload& o) {
  const Vec3 forward = crack_forward(m, splitter, p);
  std::size_t best = SIZE_MAX;
  double best_along = 0.587;  // cos^2 40 degrees
  for (std::int32_t t : splitter.fan(p))
    for (std::size_t slot = 3 * std::size_t(t); slot < 3 * std::size_t(t) + 3; ++slot) {
      const std::int32_t tw = splitter.twin(slot);
      const std::int32_t a = m.triangles[slot], b = m.triangles[next_slot(slot)];
      if (tw < 0 || (a != p && b != p)) continue;
      const double* n = rest_[slot / 3].n[slot % 3];
      const double along = std::pow(n[0] * o.du + n[1] * o.dv, 2);
      const std::size_t key = std::min(slot, std::size_t(tw));
      const std::int32_t other = a == p ? b : a;
      if (forward.dot(rest_position(m, other) - rest_position(m, p)) < 0.0) continue;
      if (along > best_along || (along == best_along && key < best)) {
        // Never an edge whose cut would cut off a scrap of a few triangles: a crack that
        // reaches a border or another crack is fine, shredding its faces into cells is not.
        if (cuts_off_scrap(splitter, slot, std::size_t(tw)) ||
            cuts_off_scrap(splitter, std::size_t(tw), slot))
          continue;
        best_along = along, best = key;
      }
    }
  return best;
}

// Would cutting this edge cut off a scrap of fewer than kScrap triangles on the slot's side?
// (A bounded flood fill over the uncut edges, the edge itself taken as cut.)
bool ProgressiveTearing::cuts_off_scrap(const Splitter& splitter, std::size_t slot,
                                        std::size_t other) {
  constexpr std::size_t kScrap = 8;
  std::vector<std::int32_t>& seen = scratch_;
  seen.assign(1, std::int32_t(slot / 3));
  for (std::size_t i = 0; i < seen.size() && seen.size() < kScrap; ++i)
    for (std::size_t e = 3 * std::size_t(seen[i]); e < 3 * std::size_t(seen[i]) + 3; ++e) {
      const std::int32_t tw = splitter.twin(e);
      if (tw < 0 || e == slot || e == other) continue;
      if (std::find(seen.begin(), seen.end(), tw / 3) == seen.end()) seen.push_back(tw / 3);
    }
  return seen.size() < kScrap;
}

// Damage grows at (v / l) min(1, (ratio - 1) / 0.1): a tip loaded 10% over the strength or more
// crosses an edge of length l in l / v, so the crack runs at v at any resolution (however sharp
// the grid resolves the stress at its tip). A crack that starts from the border counts l as
// kStartLength whatever the grid, so that the delay before it starts, and so the load at which
// the sheet starts to tear, does not depend on the resolution. An edge whose damage reaches 1
// is a candidate.
void ProgressiveTearing::grow_damage(const Splitter& splitter, std::int32_t p, std::size_t slot,
                                     const Overload& o, double dt) {
  constexpr double kStartLength = 0.01;  // m
  double& damage = damage_[slot];
  const double length =
      splitter.on_cloth_border(p) ? kStartLength : rest_[slot / 3].length[slot % 3];
  damage = crack_speed_ > 0.0
               ? damage + dt * crack_speed_ / length * std::min(1.0, (o.ratio - 1.0) / 0.1)
               : 1.0;
  if (damage >= 1.0) {
    candidates_.push_back({o.ratio, std::int32_t(slot)});
    sigma1_of_[slot] = o.sigma1;
  }
}

// Most overloaded first, at most max_per_step; equal ratios by slot, so the order never depends
// on anything else.
void ProgressiveTearing::take_most_overloaded(std::vector<std::int32_t>& slots,
                                              std::vector<double>& loads) {
  const std::size_t take = std::min(candidates_.size(), std::size_t(max_per_step_));
  std::partial_sort(candidates_.begin(), candidates_.begin() + std::ptrdiff_t(take),
                    candidates_.end(), [](const auto& a, const auto& b) {
                      return a.first != b.first ? a.first > b.first : a.second < b.second;
                    });
  for (std::size_t i = 0; i < take; ++i) {
    slots.push_back(candidates_[i].second);
    loads.push_back(sigma1_of_[std::size_t(candidates_[i].second)]);
  }
}

void ProgressiveTearing::save(BinaryWriter& out) const {
  out.put(damage_);
  out.put(sigma1_of_);
  out.put(stamp_of_);
  out.put(stamp_);
}

void ProgressiveTearing::load(BinaryReader& in) {
  in.get(damage_, damage_.size(), "the tearing damage");
  in.get(sigma1_of_, sigma1_of_.size(), "the tearing stresses");
  in.get(stamp_of_, stamp_of_.size(), "the tearing stamps");
  in.get(stamp_);
}

}  // namespace drape::detail
