// The batch kernels of xpbd_kernel.h. Each is one loop over the slots of a colour that the
// compiler turns into SIMD gathers, arithmetic and scatters (`omp simd`: the colouring is the
// promise that no two lanes touch the same particle). The functions are compiled for AVX-512,
// AVX2 and plain x86-64, and the best one is chosen when the program starts (GCC's and
// Clang's target_clones); elsewhere the loop is compiled once for the target. This file is built
// with -ffp-contract=off, so a lane gives the same bits whatever the batch, the thread's share
// or the vector width: the result does not depend on the thread count.
#include "solvers/xpbd_kernel.h"

#include <cmath>

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__SANITIZE_ADDRESS__) && \
    !defined(__clang__)
#define DRAPE_SIMD_CLONES \
  __attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
#else
#define DRAPE_SIMD_CLONES
#endif

namespace drape::detail {

namespace {

// With d = x_a - x_b and g = dlambda / |d|, the corrections are w_a g d and -w_b g d: one
// division gives both the multiplier's step and the direction.
template <class Real>
[[gnu::always_inline]] inline void solve(DistanceTable<Real>& t, Particles<Real>& p,
                                         std::ptrdiff_t begin, std::ptrdiff_t end) {
  const std::int32_t* __restrict sa = t.a.data();
  const std::int32_t* __restrict sb = t.b.data();
  const Real* __restrict rest = t.rest.data();
  const Real* __restrict alpha = t.alpha.data();
  Real* __restrict lambda = t.lambda.data();
  Real* __restrict x = p.x.data();
  Real* __restrict y = p.y.data();
  Real* __restrict z = p.z.data();
  const Real* __restrict w = p.w.data();
#pragma omp simd
  for (std::ptrdiff_t k = begin; k < end; ++k) {
    const std::int32_t a = sa[k], b = sb[k];
    const Real xa = x[a], ya = y[a], za = z[a], xb = x[b], yb = y[b], zb = z[b];
    const Real wa = w[a], wb = w[b], al = alpha[k];
    const Real dx = xa - xb, dy = ya - yb, dz = za - zb;
    const Real len = std::sqrt(dx * dx + dy * dy + dz * dz);
    const bool active = al >= Real(0) && wa + wb > Real(0) && len > Real(1e-9);
    const Real denom = active ? (wa + wb + al) * len : Real(1);
    const Real g = active ? (-(len - rest[k]) - al * lambda[k]) / denom : Real(0);
    lambda[k] += g * len;
    x[a] = xa + wa * g * dx, y[a] = ya + wa * g * dy, z[a] = za + wa * g * dz;
    x[b] = xb - wb * g * dx, y[b] = yb - wb * g * dy, z[b] = zb - wb * g * dz;
  }
}

// The relative velocity along the spring is multiplied by 1 / (1 + c h (w_a + w_b)), stable for
// any c and h. With d unnormalised, (v_rel . d) d / |d|^2 is that velocity: no square root.
template <class Real>
[[gnu::always_inline]] inline void damp(const DistanceTable<Real>& t, Particles<Real>& p, Real h,
                                        std::ptrdiff_t begin, std::ptrdiff_t end) {
  const std::int32_t* __restrict sa = t.a.data();
  const std::int32_t* __restrict sb = t.b.data();
  const Real* __restrict damping = t.damping.data();
  const Real* __restrict x = p.x.data();
  const Real* __restrict y = p.y.data();
  const Real* __restrict z = p.z.data();
  const Real* __restrict w = p.w.data();
  Real* __restrict vx = p.vx.data();
  Real* __restrict vy = p.vy.data();
  Real* __restrict vz = p.vz.data();
#pragma omp simd
  for (std::ptrdiff_t k = begin; k < end; ++k) {
    const std::int32_t a = sa[k], b = sb[k];
    const Real c = damping[k], wa = w[a], wb = w[b];
    const Real dx = x[a] - x[b], dy = y[a] - y[b], dz = z[a] - z[b];
    const Real len2 = dx * dx + dy * dy + dz * dz;
    const Real vax = vx[a], vay = vy[a], vaz = vz[a], vbx = vx[b], vby = vy[b], vbz = vz[b];
    const bool active = c > Real(0) && wa + wb > Real(0) && len2 > Real(1e-18);
    const Real rel = (vax - vbx) * dx + (vay - vby) * dy + (vaz - vbz) * dz;
    const Real denom = active ? (Real(1) + c * h * (wa + wb)) * len2 : Real(1);
    const Real q = active ? -rel * c * h / denom : Real(0);
    vx[a] = vax + wa * q * dx, vy[a] = vay + wa * q * dy, vz[a] = vaz + wa * q * dz;
    vx[b] = vbx - wb * q * dx, vy[b] = vby - wb * q * dy, vz[b] = vbz - wb * q * dz;
  }
}

}  // namespace

DRAPE_SIMD_CLONES
void solve_distances(DistanceTable<float>& t, Particles<float>& p, std::ptrdiff_t begin,
                     std::ptrdiff_t end) {
  solve(t, p, begin, end);
}
DRAPE_SIMD_CLONES
void solve_distances(DistanceTable<double>& t, Particles<double>& p, std::ptrdiff_t begin,
                     std::ptrdiff_t end) {
  solve(t, p, begin, end);
}
DRAPE_SIMD_CLONES
void damp_distances(const DistanceTable<float>& t, Particles<float>& p, float h,
                    std::ptrdiff_t begin, std::ptrdiff_t end) {
  damp(t, p, h, begin, end);
}
DRAPE_SIMD_CLONES
void damp_distances(const DistanceTable<double>& t, Particles<double>& p, double h,
                    std::ptrdiff_t begin, std::ptrdiff_t end) {
  damp(t, p, h, begin, end);
}

}  // namespace drape::detail
