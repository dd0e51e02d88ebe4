// The small geometric pieces the self-collision files share: an axis-aligned box, a view of
// particle positions, and the box and segment tests that the candidate search
// (self_candidates.cpp), the contact response (self.cpp) and the intersection count
// (self_intersections.cpp) all run.
#pragma once

#include <drape/model.h>
#include <drape/state.h>

#include <algorithm>
#include <cstdint>

namespace drape::detail {

struct Box {
  Vec3 lo, hi;
};

// A read-only view of particle positions held as three arrays (metres), such as the positions
// at the start of the step: one argument instead of three vectors.
struct Positions {
  const double* x;
  const double* y;
  const double* z;
  Vec3 operator[](std::int32_t i) const { return {x[i], y[i], z[i]}; }
};

inline Vec3 at(const State& s, std::int32_t i) {
  return {s.x[i], s.y[i], s.z[i]};
}
inline Vec3 rest(const Model& m, std::int32_t i) {
  return {m.rest_x[i], m.rest_y[i], m.rest_z[i]};
}

// Closest points of segments p1-p2 and q1-q2: parameters s, t in [0, 1] (Ericson,
// "Real-Time Collision Detection" 5.1.9).
inline void closest_segments(const Vec3& p1, const Vec3& p2, const Vec3& q1, const Vec3& q2,
                             double& s, double& t) {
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

// The largest gap between boxes [lo_a, hi_a] and [lo_b, hi_b] along an axis (negative where they
// overlap): a lower bound on the distance between what they hold.
inline double box_gap(const Vec3& lo_a, const Vec3& hi_a, const Vec3& lo_b, const Vec3& hi_b) {
  return std::max((lo_b - hi_a).maxCoeff(), (lo_a - hi_b).maxCoeff());
}

inline bool overlap(const Box& a, const Box& b) {
  return (a.lo.array() <= b.hi.array()).all() && (b.lo.array() <= a.hi.array()).all();
}

}  // namespace drape::detail
