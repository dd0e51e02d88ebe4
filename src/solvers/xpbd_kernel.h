// The float32 batch kernels of the XPBD solver (solvers/xpbd.cpp): distance constraints and
// their damping, over graph-coloured batches in SIMD lanes.
//
// Float is the default (`simulation.precision = "float"`), double the reference. Why float is
// safe here: the kernels see positions relative to an origin on the cloth (so
// |x| is about the cloth's size, an ulp of 6e-8 m on a 1 m sheet) and only ever produce a
// correction, which the solver adds to its double positions: the state, the time, the energies
// and the velocities stay double. A spring's length is then known to 1e-7 of itself, far below
// any strain a cloth run resolves; tests/xpbd_float_test.cpp holds the peer scene's float and
// double runs within 1e-4 m.
//
// Layout: each particle is four numbers in a row, x, y, z and the inverse mass (velocities
// likewise, with a 0), so that a constraint's two ends are two vector loads and two stores: the
// kernels work across the coordinates of one constraint in 4-wide vectors (SSE for float, AVX
// for double), which on this kind of machine beats gathering 16 constraints into lanes (AVX-512
// gathers and scatters cost more than the arithmetic they feed). One dummy particle at index
// `count` (inverse mass 0, at the origin) takes the padding slots, so that each colour is whole
// batches of kLanes slots and a thread's share of a colour is whole batches.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace drape::detail {

inline constexpr std::ptrdiff_t kLanes = 16;  // slots per batch

// Positions (m, relative to the step's origin), inverse masses (1/kg) and velocities (m/s), in
// float (the default) or double (`simulation.precision`).
template <class Real>
struct Particles {
  std::vector<Real> p;    // 4 per particle: x, y, z (m), w (1/kg)
  std::vector<Real> v;    // 4 per particle: vx, vy, vz (m/s), 0
  std::size_t count = 0;  // real particles; index `count` is the dummy

  void resize(std::size_t particles) {
    count = particles;
    p.assign(4 * (particles + 1), Real(0));
    v.assign(4 * (particles + 1), Real(0));
  }
  Real* at(std::size_t i) { return &p[4 * i]; }
  const Real* at(std::size_t i) const { return &p[4 * i]; }
};

// Distance constraints in colour order, each colour padded to whole batches: colour c is slots
// offset[c] .. offset[c+1]. Slots of the overflow colour `serial` (-1 if none) may share
// particles and are solved one after the other. `slot[k]` is the spring of slot k (-1: padding).
template <class Real>
struct DistanceTable {
  std::vector<std::int32_t> a, b, spring;
  std::vector<Real> rest;     // m
  std::vector<Real> alpha;    // 1 / (k h^2), 1/kg; < 0 = inactive (torn, padding, no k)
  std::vector<Real> damping;  // N*s/m
  std::vector<Real> lambda;   // kg*m, the step's multiplier
  std::vector<std::int32_t> offset;
  int serial = -1;
  bool any_damping = false;

  std::size_t colours() const { return offset.empty() ? 0 : offset.size() - 1; }
};

// Slots begin .. end of `t`, all in one colour: the XPBD update of each distance constraint
// C = |x_a - x_b| - l (Macklin, Mueller & Chentanez 2016, eq. 18).
void solve_distances(DistanceTable<float>& t, Particles<float>& p, std::ptrdiff_t begin,
                     std::ptrdiff_t end);
void solve_distances(DistanceTable<double>& t, Particles<double>& p, std::ptrdiff_t begin,
                     std::ptrdiff_t end);
// Backward Euler of each spring's damping force -c v_rel on its two ends, slots begin .. end.
void damp_distances(const DistanceTable<float>& t, Particles<float>& p, float h,
                    std::ptrdiff_t begin, std::ptrdiff_t end);
void damp_distances(const DistanceTable<double>& t, Particles<double>& p, double h,
                    std::ptrdiff_t begin, std::ptrdiff_t end);

// Colour groups of items (hinges, angle springs): colour c is positions offset[c] ..
// offset[c+1] of `order` (the item at each position); no two in a colour share a particle,
// except in the overflow colour `serial` (-1 if none).
struct Colouring {
  std::vector<std::int32_t> order, offset;
  int serial = -1;
};

}  // namespace drape::detail
