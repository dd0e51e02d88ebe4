#include "tearing/progressive.h"

#include <algorithm>
#include <cmath>

namespace drape::detail {

ProgressiveTearing::ProgressiveTearing(const Model& m, const Settings& settings)
    : stretch_warp_(settings.material.stretch_warp),
      stretch_weft_(settings.material.stretch_weft),
      shear_(settings.material.shear),
      strength_warp_(settings.tearing.strength_warp),
      strength_weft_(settings.tearing.strength_weft),
      crack_speed_(settings.tearing.crack_speed),
      max_per_step_(settings.tearing.max_per_step) {
  const std::size_t tris = m.triangles.size() / 3;
  rest_.resize(tris);
  sigma_.assign(3 * tris, 0.0);
  damage_.assign(m.triangles.size(), 0.0);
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
  const std::size_t tris = rest_.size();
  for (std::size_t t = 0; t < tris; ++t) {
    const std::int32_t* v = &m.triangles[3 * t];
    const Vec3 x0(s.x[v[0]], s.y[v[0]], s.z[v[0]]);
    const Vec3 d1 = Vec3(s.x[v[1]], s.y[v[1]], s.z[v[1]]) - x0,
               d2 = Vec3(s.x[v[2]], s.y[v[2]], s.z[v[2]]) - x0;
    const double* inv = rest_[t].inv;
    const Vec3 fu = d1 * inv[0] + d2 * inv[2], fv = d1 * inv[1] + d2 * inv[3];  // F's columns
    const double euu = 0.5 * (fu.squaredNorm() - 1.0), evv = 0.5 * (fv.squaredNorm() - 1.0),
                 euv = 0.5 * fu.dot(fv);
    sigma_[3 * t] = stretch_warp_ * euu;
    sigma_[3 * t + 1] = stretch_weft_ * evv;
    sigma_[3 * t + 2] = shear_ * 2.0 * euv;
  }
  auto traction = [this](std::size_t slot) {
    const std::size_t t = slot / 3;
    const double* n = rest_[t].n[slot % 3];
    const double* sg = &sigma_[3 * t];
    return sg[0] * n[0] * n[0] + sg[1] * n[1] * n[1] + 2.0 * sg[2] * n[0] * n[1];
  };
  // Would cutting this edge cut off a scrap of fewer than kScrap triangles on the slot's side?
  // (A bounded flood fill over the uncut edges, the edge itself taken as cut.)
  constexpr std::size_t kScrap = 8;
  auto scrap = [&](std::size_t slot, std::size_t other) {
    std::vector<std::int32_t>& seen = scratch_;
    seen.assign(1, std::int32_t(slot / 3));
    for (std::size_t i = 0; i < seen.size() && seen.size() < kScrap; ++i)
      for (std::size_t e = 3 * std::size_t(seen[i]); e < 3 * std::size_t(seen[i]) + 3; ++e) {
        const std::int32_t tw = splitter.twin(e);
        if (tw < 0 || e == slot || e == other) continue;
        if (std::find(seen.begin(), seen.end(), tw / 3) == seen.end()) seen.push_back(tw / 3);
      }
    return seen.size() < kScrap;
  };
  candidates_.clear();
  peak_ = 0.0;
  candidates_.clear();
  peak_ = 0.0;
  for (std::size_t slot = 0; slot < damage_.size(); ++slot) {
    const std::int32_t tw = splitter.twin(slot);
    if (tw < 0 || std::size_t(tw) < slot) continue;
    const double load = 0.5 * (traction(slot) + traction(std::size_t(tw)));
    const double* n = rest_[slot / 3].n[slot % 3];
    const double strength = strength_warp_ * n[0] * n[0] + strength_weft_ * n[1] * n[1];
    const double ratio = load / strength;
    peak_ = std::max(peak_, ratio);
    if (ratio <= 1.0) continue;
    // A crack grows from the border or from a crack's faces: an edge tears only if one of its
    // ends is there, so each tip advances at most one edge per l / v.
    const std::int32_t a = m.triangles[slot], b = m.triangles[slot - slot % 3 + (slot % 3 + 1) % 3];
    // A crack runs across the largest principal stress: the edge's normal must lie within 30
    // degrees of it, or a tip would also send cracks off sideways wherever the tension across
    // an oblique edge passes the strength.
    {
      const double* sa = &sigma_[3 * (slot / 3)];
      const double* sb = &sigma_[3 * (std::size_t(tw) / 3)];
      const double suu = 0.5 * (sa[0] + sb[0]), svv = 0.5 * (sa[1] + sb[1]),
                   suv = 0.5 * (sa[2] + sb[2]);
      const double angle = 0.5 * std::atan2(2.0 * suv, suu - svv);  // of sigma_1
      const double along = n[0] * std::cos(angle) + n[1] * std::sin(angle);
      if (along * along < 0.75) continue;
    }
    const bool border_a = splitter.on_border(a), border_b = splitter.on_border(b);
    if (!border_a && !border_b) continue;
    // An edge between two border particles (two tips meeting, or a crack reaching the other
    // side) may tear, unless that would cut off a scrap of a few triangles: a crack that
    // branches next to its own faces would otherwise shred them into single cells.
    if (border_a && border_b && (scrap(slot, std::size_t(tw)) || scrap(std::size_t(tw), slot)))
      continue;
    double& damage = damage_[slot];
    damage = crack_speed_ > 0.0 ? damage + dt * crack_speed_ / rest_[slot / 3].length[slot % 3] *
                                               (1.0 - 1.0 / ratio)
                                : 1.0;
    if (damage >= 1.0) candidates_.push_back({ratio, std::int32_t(slot)});
  }
  // Most overloaded first; equal ratios by slot, so the order never depends on anything else.
  const std::size_t take = std::min(candidates_.size(), std::size_t(max_per_step_));
  std::partial_sort(candidates_.begin(), candidates_.begin() + std::ptrdiff_t(take),
                    candidates_.end(), [](const auto& a, const auto& b) {
                      return a.first != b.first ? a.first > b.first : a.second < b.second;
                    });
  for (std::size_t i = 0; i < take; ++i) {
    const auto slot = std::size_t(candidates_[i].second);
    const double* n = rest_[slot / 3].n[slot % 3];
    slots.push_back(std::int32_t(slot));
    loads.push_back(candidates_[i].first *
                    (strength_warp_ * n[0] * n[0] + strength_weft_ * n[1] * n[1]));
  }
}

}  // namespace drape::detail
