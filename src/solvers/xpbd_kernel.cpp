// The kernels of xpbd_kernel.h: one loop over the slots of a colour, each constraint's two
// particles loaded as two 4-wide vectors (GCC and Clang vector extensions: SSE for float, AVX or
// two SSE halves for double), with the w lane kept as it is. This file is built with
// -ffp-contract=off and each slot is computed the same way wherever it falls, so a thread's
// share of a colour does not change a bit: the result does not depend on the thread count.
#include "solvers/xpbd_kernel.h"

#include <cmath>
#include <cstring>

#if defined(__SSE2__)
#include <immintrin.h>
#endif

namespace drape::detail {

namespace {

template <class Real>
struct Wide;
template <>
struct Wide<float> {
  typedef float type __attribute__((vector_size(16)));
};
template <>
struct Wide<double> {
  typedef double type __attribute__((vector_size(32)));
};

template <class Real>
using V = typename Wide<Real>::type;

template <class Real>
V<Real> load(const Real* p) {
  V<Real> v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

template <class Real>
void store(Real* p, V<Real> v) {
  std::memcpy(p, &v, sizeof v);
}

// With d = x_a - x_b and g = dlambda / |d|, the corrections are w_a g d and -w_b g d: one
// division gives both the multiplier's step and the direction (Macklin, Mueller & Chentanez
// 2016, eq. 18).
template <class Real>
void solve(DistanceTable<Real>& t, Particles<Real>& particles, std::ptrdiff_t begin,
           std::ptrdiff_t end) {
  const std::int32_t* __restrict sa = t.a.data();
  const std::int32_t* __restrict sb = t.b.data();
  const Real* __restrict rest = t.rest.data();
  const Real* __restrict alpha = t.alpha.data();
  Real* __restrict lambda = t.lambda.data();
  Real* __restrict p = particles.p.data();
  const V<Real> xyz = {Real(1), Real(1), Real(1), Real(0)};
  for (std::ptrdiff_t k = begin; k < end; ++k) {
    Real* pa = p + 4 * std::ptrdiff_t(sa[k]);
    Real* pb = p + 4 * std::ptrdiff_t(sb[k]);
    const V<Real> xa = load(pa), xb = load(pb);
    const V<Real> d = (xa - xb) * xyz;
    const Real wa = xa[3], wb = xb[3], al = alpha[k];
    const Real len = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    if (!(al >= Real(0) && wa + wb > Real(0) && len > Real(1e-9))) continue;
    const Real g = (-(len - rest[k]) - al * lambda[k]) / ((wa + wb + al) * len);
    lambda[k] += g * len;
    const V<Real> step = g * d;
    store(pa, xa + wa * step);
    store(pb, xb - wb * step);
  }
}

// The relative velocity along the spring is multiplied by 1 / (1 + c h (w_a + w_b)), stable for
// any c and h. With d unnormalised, (v_rel . d) d / |d|^2 is that velocity: no square root.
template <class Real>
void damp(const DistanceTable<Real>& t, Particles<Real>& particles, Real h, std::ptrdiff_t begin,
          std::ptrdiff_t end) {
  const std::int32_t* __restrict sa = t.a.data();
  const std::int32_t* __restrict sb = t.b.data();
  const Real* __restrict damping = t.damping.data();
  const Real* __restrict p = particles.p.data();
  Real* __restrict v = particles.v.data();
  const V<Real> xyz = {Real(1), Real(1), Real(1), Real(0)};
  for (std::ptrdiff_t k = begin; k < end; ++k) {
    const Real c = damping[k];
    if (!(c > Real(0))) continue;
    const std::ptrdiff_t a = 4 * std::ptrdiff_t(sa[k]), b = 4 * std::ptrdiff_t(sb[k]);
    const V<Real> xa = load(p + a), xb = load(p + b);
    const Real wa = xa[3], wb = xb[3];
    const V<Real> d = (xa - xb) * xyz;
    const Real len2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
    if (!(wa + wb > Real(0) && len2 > Real(1e-18))) continue;
    const V<Real> va = load(v + a), vb = load(v + b), rel = (va - vb) * d;
    const Real q = -(rel[0] + rel[1] + rel[2]) * c * h / ((Real(1) + c * h * (wa + wb)) * len2);
    const V<Real> step = q * d;
    store(v + a, va + wa * step);
    store(v + b, vb - wb * step);
  }
}

#if defined(__SSE2__)
// Four float constraints at once: their eight particles loaded as rows and transposed into
// x, y, z, w columns (the layout NvCloth's SwSolver uses), the update of `solve` in SSE lanes
// (one square root and one division for four), and transposed back. Inactive lanes get g = 0
// and store their particles unchanged.
struct Ends {
  __m128 x, y, z, w;
};

inline Ends gather4(float* const q[4]) {
  Ends e{_mm_loadu_ps(q[0]), _mm_loadu_ps(q[1]), _mm_loadu_ps(q[2]), _mm_loadu_ps(q[3])};
  _MM_TRANSPOSE4_PS(e.x, e.y, e.z, e.w);
  return e;
}

inline void scatter4(float* const q[4], Ends e) {
  _MM_TRANSPOSE4_PS(e.x, e.y, e.z, e.w);
  _mm_storeu_ps(q[0], e.x), _mm_storeu_ps(q[1], e.y), _mm_storeu_ps(q[2], e.z),
      _mm_storeu_ps(q[3], e.w);
}

void solve_sse(DistanceTable<float>& t, Particles<float>& particles, std::ptrdiff_t begin,
               std::ptrdiff_t end) {
  float* p = particles.p.data();
  const __m128 zero = _mm_setzero_ps(), one = _mm_set1_ps(1.0f), tiny = _mm_set1_ps(1e-9f);
  for (std::ptrdiff_t k = begin; k < end; k += 4) {
    float* qa[4];
    float* qb[4];
    for (int j = 0; j < 4; ++j) qa[j] = p + 4 * std::ptrdiff_t(t.a[std::size_t(k + j)]);
    for (int j = 0; j < 4; ++j) qb[j] = p + 4 * std::ptrdiff_t(t.b[std::size_t(k + j)]);
    Ends a = gather4(qa), b = gather4(qb);
    const __m128 dx = _mm_sub_ps(a.x, b.x), dy = _mm_sub_ps(a.y, b.y), dz = _mm_sub_ps(a.z, b.z);
    const __m128 len = _mm_sqrt_ps(
        _mm_add_ps(_mm_add_ps(_mm_mul_ps(dx, dx), _mm_mul_ps(dy, dy)), _mm_mul_ps(dz, dz)));
    const __m128 al = _mm_loadu_ps(&t.alpha[std::size_t(k)]);
    const __m128 rest = _mm_loadu_ps(&t.rest[std::size_t(k)]);
    __m128 lambda = _mm_loadu_ps(&t.lambda[std::size_t(k)]);
    const __m128 w = _mm_add_ps(a.w, b.w);
    const __m128 active = _mm_and_ps(_mm_and_ps(_mm_cmpge_ps(al, zero), _mm_cmpgt_ps(w, zero)),
                                     _mm_cmpgt_ps(len, tiny));
    const __m128 denom = _mm_or_ps(_mm_and_ps(active, _mm_mul_ps(_mm_add_ps(w, al), len)),
                                   _mm_andnot_ps(active, one));
    const __m128 num = _mm_sub_ps(_mm_sub_ps(zero, _mm_sub_ps(len, rest)), _mm_mul_ps(al, lambda));
    const __m128 g = _mm_and_ps(active, _mm_div_ps(num, denom));
    lambda = _mm_add_ps(lambda, _mm_mul_ps(g, len));
    _mm_storeu_ps(&t.lambda[std::size_t(k)], lambda);
    const __m128 sx = _mm_mul_ps(g, dx), sy = _mm_mul_ps(g, dy), sz = _mm_mul_ps(g, dz);
    a.x = _mm_add_ps(a.x, _mm_mul_ps(a.w, sx)), a.y = _mm_add_ps(a.y, _mm_mul_ps(a.w, sy)),
    a.z = _mm_add_ps(a.z, _mm_mul_ps(a.w, sz));
    b.x = _mm_sub_ps(b.x, _mm_mul_ps(b.w, sx)), b.y = _mm_sub_ps(b.y, _mm_mul_ps(b.w, sy)),
    b.z = _mm_sub_ps(b.z, _mm_mul_ps(b.w, sz));
    scatter4(qa, a), scatter4(qb, b);
  }
}

// The damping pass four springs at a time, likewise: positions and velocities of both ends
// transposed in, the velocities transposed back.
void damp_sse(const DistanceTable<float>& t, Particles<float>& particles, float h,
              std::ptrdiff_t begin, std::ptrdiff_t end) {
  float* p = particles.p.data();
  float* v = particles.v.data();
  const __m128 zero = _mm_setzero_ps(), one = _mm_set1_ps(1.0f), tiny = _mm_set1_ps(1e-18f);
  const __m128 hh = _mm_set1_ps(h);
  for (std::ptrdiff_t k = begin; k < end; k += 4) {
    const __m128 c = _mm_loadu_ps(&t.damping[std::size_t(k)]);
    if (_mm_movemask_ps(_mm_cmpgt_ps(c, zero)) == 0) continue;
    float *qa[4], *qb[4], *ua[4], *ub[4];
    for (int j = 0; j < 4; ++j) {
      const std::ptrdiff_t a = 4 * std::ptrdiff_t(t.a[std::size_t(k + j)]);
      const std::ptrdiff_t b = 4 * std::ptrdiff_t(t.b[std::size_t(k + j)]);
      qa[j] = p + a, qb[j] = p + b, ua[j] = v + a, ub[j] = v + b;
    }
    const Ends xa = gather4(qa), xb = gather4(qb);
    Ends va = gather4(ua), vb = gather4(ub);
    const __m128 dx = _mm_sub_ps(xa.x, xb.x), dy = _mm_sub_ps(xa.y, xb.y),
                 dz = _mm_sub_ps(xa.z, xb.z);
    const __m128 len2 =
        _mm_add_ps(_mm_add_ps(_mm_mul_ps(dx, dx), _mm_mul_ps(dy, dy)), _mm_mul_ps(dz, dz));
    const __m128 w = _mm_add_ps(xa.w, xb.w);
    const __m128 active = _mm_and_ps(_mm_and_ps(_mm_cmpgt_ps(c, zero), _mm_cmpgt_ps(w, zero)),
                                     _mm_cmpgt_ps(len2, tiny));
    const __m128 rel = _mm_add_ps(
        _mm_add_ps(_mm_mul_ps(_mm_sub_ps(va.x, vb.x), dx), _mm_mul_ps(_mm_sub_ps(va.y, vb.y), dy)),
        _mm_mul_ps(_mm_sub_ps(va.z, vb.z), dz));
    const __m128 ch = _mm_mul_ps(c, hh);
    const __m128 denom =
        _mm_or_ps(_mm_and_ps(active, _mm_mul_ps(_mm_add_ps(one, _mm_mul_ps(ch, w)), len2)),
                  _mm_andnot_ps(active, one));
    const __m128 q = _mm_and_ps(active, _mm_div_ps(_mm_mul_ps(_mm_sub_ps(zero, rel), ch), denom));
    const __m128 sx = _mm_mul_ps(q, dx), sy = _mm_mul_ps(q, dy), sz = _mm_mul_ps(q, dz);
    va.x = _mm_add_ps(va.x, _mm_mul_ps(xa.w, sx)), va.y = _mm_add_ps(va.y, _mm_mul_ps(xa.w, sy)),
    va.z = _mm_add_ps(va.z, _mm_mul_ps(xa.w, sz));
    vb.x = _mm_sub_ps(vb.x, _mm_mul_ps(xb.w, sx)), vb.y = _mm_sub_ps(vb.y, _mm_mul_ps(xb.w, sy)),
    vb.z = _mm_sub_ps(vb.z, _mm_mul_ps(xb.w, sz));
    scatter4(ua, va), scatter4(ub, vb);
  }
}
#endif

}  // namespace

// Whole batches go four at a time in SSE where there is SSE; the overflow colour's single slots
// (and other machines) by the 4-wide loop above.
void solve_distances(DistanceTable<float>& t, Particles<float>& p, std::ptrdiff_t begin,
                     std::ptrdiff_t end) {
#if defined(__SSE2__)
  if ((end - begin) % 4 == 0) return solve_sse(t, p, begin, end);
#endif
  solve(t, p, begin, end);
}
void solve_distances(DistanceTable<double>& t, Particles<double>& p, std::ptrdiff_t begin,
                     std::ptrdiff_t end) {
  solve(t, p, begin, end);
}
void damp_distances(const DistanceTable<float>& t, Particles<float>& p, float h,
                    std::ptrdiff_t begin, std::ptrdiff_t end) {
#if defined(__SSE2__)
  if ((end - begin) % 4 == 0) return damp_sse(t, p, h, begin, end);
#endif
  damp(t, p, h, begin, end);
}
void damp_distances(const DistanceTable<double>& t, Particles<double>& p, double h,
                    std::ptrdiff_t begin, std::ptrdiff_t end) {
  damp(t, p, h, begin, end);
}

}  // namespace drape::detail
