// Colliders: each shape is a file with a signed-distance query and a pass over the particles;
// the contact response they share is `respond` below. Adding a shape adds one file and one case
// to the list in collision/collide.cpp.
#pragma once

#include <drape/settings.h>
#include <drape/state.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace drape::detail {

inline constexpr std::size_t kCollideGrain = 2048;  // fewer particles: one thread

// Pushes particle i out to distance `thickness` along the outward normal n (phi < 0 is the
// depth below the offset surface) and applies the velocity response: an inelastic normal
// impulse (restitution e) and Coulomb friction with the velocity-level cap of
// Bridson, Fedkiw & Anderson 2002, eq. (2): v_t *= max(0, 1 - mu * dv_n / |v_t|).
inline void respond(State& s, std::size_t i, double phi, double nx, double ny, double nz,
                    double friction, double restitution) {
  s.x[i] -= phi * nx;
  s.y[i] -= phi * ny;
  s.z[i] -= phi * nz;
  const double vn = s.vx[i] * nx + s.vy[i] * ny + s.vz[i] * nz;
  if (vn >= 0.0) return;  // already separating
  const double tx = s.vx[i] - vn * nx, ty = s.vy[i] - vn * ny, tz = s.vz[i] - vn * nz;
  const double vt = std::sqrt(tx * tx + ty * ty + tz * tz);
  const double dvn = -(1.0 + restitution) * vn;  // > 0
  const double keep = vt > 0.0 ? std::max(0.0, 1.0 - friction * dvn / vt) : 0.0;
  const double vn_new = -restitution * vn;
  s.vx[i] = keep * tx + vn_new * nx;
  s.vy[i] = keep * ty + vn_new * ny;
  s.vz[i] = keep * tz + vn_new * nz;
}

// Signed distance to a collider's offset surface (thickness included: phi < 0 is inside it)
// and the outward normal there, for solvers that turn contacts into constraints.
struct ContactQuery {
  double phi;
  double nx, ny, nz;
};
ContactQuery plane_query(const ColliderSettings& c, double x, double y, double z);
ContactQuery sphere_query(const ColliderSettings& c, double x, double y, double z);
ContactQuery collider_query(const ColliderSettings& c, double x, double y, double z);

// Each particle is handled on its own, so the passes run on `threads` OpenMP threads.
void collide_plane(const ColliderSettings& c, State& s, int threads);
void collide_sphere(const ColliderSettings& c, State& s, int threads);
std::size_t count_inside_plane(const ColliderSettings& c, const State& s);
std::size_t count_inside_sphere(const ColliderSettings& c, const State& s);

// All colliders, in scene order; only particles with inverse mass > 0 are moved.
void collide_all(const std::vector<ColliderSettings>& colliders, State& s, int threads);
// Free particles whose centre is inside any collider's surface (deeper than 1 nm).
std::size_t count_penetrations(const std::vector<ColliderSettings>& colliders, const State& s);

}  // namespace drape::detail
