#include "solvers/solver.h"

#include <cmath>

namespace drape {

void StepContext::allocate(const Model& model) {
  const std::size_t n = model.particle_count, e = model.springs.size();
  for (auto* v : {&fx, &fy, &fz}) v->assign(n, 0.0);
  for (auto* v : {&spring_fx, &spring_fy, &spring_fz, &spring_length, &spring_tension})
    v->assign(e, 0.0);
  adjacency_offset.assign(n + 1, 0);
  for (std::size_t k = 0; k < e; ++k) {
    ++adjacency_offset[std::size_t(model.springs.a[k]) + 1];
    ++adjacency_offset[std::size_t(model.springs.b[k]) + 1];
  }
  for (std::size_t i = 0; i < n; ++i) adjacency_offset[i + 1] += adjacency_offset[i];
  adjacency.assign(2 * e, 0);
  std::vector<std::int32_t> fill(adjacency_offset.begin(), adjacency_offset.end() - 1);
  for (std::size_t k = 0; k < e; ++k) {  // increasing k: each particle's list comes out sorted
    adjacency[std::size_t(fill[std::size_t(model.springs.a[k])]++)] = std::int32_t(2 * k);
    adjacency[std::size_t(fill[std::size_t(model.springs.b[k])]++)] = std::int32_t(2 * k + 1);
  }
  have_forces = false;
}

namespace {

// Pass 1. The report's Hooke spring F_ij = -k (|x_i - x_j| - l) u_ij, plus damping along the
// spring, -c ((v_i - v_j) . u_ij) u_ij, which removes relative motion along it and never across.
void spring_forces(const Springs& sp, const State& s, StepContext& ctx) {
  const std::int32_t* __restrict a = sp.a.data();
  const std::int32_t* __restrict b = sp.b.data();
  const double* __restrict rest = sp.rest.data();
  const double* __restrict k = s.stiffness.data();
  const double* __restrict c = s.damping.data();
  const double* __restrict x = s.x.data(), * __restrict y = s.y.data(), * __restrict z = s.z.data();
  const double* __restrict vx = s.vx.data(), * __restrict vy = s.vy.data(), * __restrict vz = s.vz.data();
  double *__restrict fx = ctx.spring_fx.data(), *__restrict fy = ctx.spring_fy.data(),
         *__restrict fz = ctx.spring_fz.data(), *__restrict length = ctx.spring_length.data(),
         *__restrict tension = ctx.spring_tension.data();
  const std::ptrdiff_t n = std::ptrdiff_t(sp.size());
#pragma omp parallel for schedule(static) \
    num_threads(ctx.threads) if (std::size_t(n) > kParallelGrain)
  for (std::ptrdiff_t e = 0; e < n; ++e) {
    const std::int32_t i = a[e], j = b[e];
    const double dx = x[i] - x[j], dy = y[i] - y[j], dz = z[i] - z[j];
    const double len = std::sqrt(dx * dx + dy * dy + dz * dz);
    const double inv = len > 1e-12 ? 1.0 / len : 0.0;  // coincident ends: no direction, no force
    const double ux = dx * inv, uy = dy * inv, uz = dz * inv;
    const double closing = (vx[i] - vx[j]) * ux + (vy[i] - vy[j]) * uy + (vz[i] - vz[j]) * uz;
    const double f = -k[e] * (len - rest[e]) - c[e] * closing;  // along u, on particle i
    length[e] = len;
    tension[e] = k[e] * (len - rest[e]);
    fx[e] = f * ux;
    fy[e] = f * uy;
    fz[e] = f * uz;
  }
}

}  // namespace

// Pass 2. Gravity m g, linear air drag -drag * area * v, and the particle's springs in order.
void gather_forces(const Model& m, const State& s, StepContext& ctx) {
  const double gx = ctx.gravity.x(), gy = ctx.gravity.y(), gz = ctx.gravity.z();
  const double drag = ctx.drag;
  const std::int32_t* __restrict offset = ctx.adjacency_offset.data();
  const std::int32_t* __restrict adj = ctx.adjacency.data();
  const double *__restrict sfx = ctx.spring_fx.data(), *__restrict sfy = ctx.spring_fy.data(),
               *__restrict sfz = ctx.spring_fz.data();
  const std::ptrdiff_t n = std::ptrdiff_t(m.particle_count);
#pragma omp parallel for schedule(static) \
    num_threads(ctx.threads) if (std::size_t(n) > kParallelGrain)
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    const double mass = m.mass[i], c = drag * m.area[i];
    double fx = mass * gx - c * s.vx[i], fy = mass * gy - c * s.vy[i], fz = mass * gz - c * s.vz[i];
    for (std::int32_t k = offset[i]; k < offset[i + 1]; ++k) {
      const std::int32_t entry = adj[k], e = entry >> 1;
      const double sign = (entry & 1) ? -1.0 : 1.0;
      fx += sign * sfx[e];
      fy += sign * sfy[e];
      fz += sign * sfz[e];
    }
    ctx.fx[i] = fx;
    ctx.fy[i] = fy;
    ctx.fz[i] = fz;
  }
}

void compute_forces(const Model& model, const State& state, StepContext& ctx) {
  // A zero-compliance (infinitely stiff) constraint has no force law: only xpbd takes those,
  // and the scene loader refuses them for the other solvers.
  spring_forces(model.springs, state, ctx);
  gather_forces(model, state, ctx);
  ctx.have_forces = true;
}

}  // namespace drape
