#include "solvers/solver.h"

#include "model/dihedral.h"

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
  const Hinges& hg = model.hinges;
  hinge_forces.allocate(n, hg.size(), 4, [&hg](std::size_t k, int j) {
    return j == 0 ? hg.a[k] : j == 1 ? hg.b[k] : j == 2 ? hg.c[k] : hg.d[k];
  });
  const AngleSprings& as = model.angles;
  angle_forces.allocate(n, as.size(), 3, [&as](std::size_t k, int j) {
    return j == 0 ? as.a[k] : j == 1 ? as.b[k] : as.c[k];
  });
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
    num_threads(ctx.in.threads) if (std::size_t(n) > kParallelGrain)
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

// Pass 1 for bending: f_i = -k (theta - theta0) d theta/d x_i on the hinge's four vertices
// (Grinspun et al. 2003; gradient from model/dihedral.h).
void compute_hinge_forces(const Hinges& hg, const State& s, StepContext& ctx) {
  const std::ptrdiff_t n = std::ptrdiff_t(hg.size());
#pragma omp parallel for schedule(static) \
    num_threads(ctx.in.threads) if (std::size_t(n) > kParallelGrain)
  for (std::ptrdiff_t h = 0; h < n; ++h) {
    const std::int32_t v[4] = {hg.a[h], hg.b[h], hg.c[h], hg.d[h]};
    Vec3 x[4], grad[4];
    for (int k = 0; k < 4; ++k) x[k] = Vec3(s.x[v[k]], s.y[v[k]], s.z[v[k]]);
    double theta = 0.0;
    const bool ok = detail::dihedral(x[0], x[1], x[2], x[3], theta, grad);
    const double f = ok ? -hg.stiffness[h] * (theta - hg.rest_angle[h]) : 0.0;
    for (int k = 0; k < 4; ++k) {
      const std::size_t slot = 4 * std::size_t(h) + std::size_t(k);
      ctx.hinge_forces.fx[slot] = ok ? f * grad[k].x() : 0.0;
      ctx.hinge_forces.fy[slot] = ok ? f * grad[k].y() : 0.0;
      ctx.hinge_forces.fz[slot] = ok ? f * grad[k].z() : 0.0;
    }
  }
}

// Pass 1 for the grid's angle springs (model/angle_spring.h), with P r = (r - t (t . r)) / l
// written out: no 3x3 matrices in the force pass (they would make it 2x slower).
void compute_angle_forces(const AngleSprings& as, const State& s, StepContext& ctx) {
  const std::ptrdiff_t n = std::ptrdiff_t(as.size());
  ElementForces& out = ctx.angle_forces;
#pragma omp parallel for schedule(static) \
    num_threads(ctx.in.threads) if (std::size_t(n) > kParallelGrain)
  for (std::ptrdiff_t k = 0; k < n; ++k) {
    const std::int32_t a = as.a[k], b = as.b[k], c = as.c[k];
    const Vec3 d1(s.x[b] - s.x[a], s.y[b] - s.y[a], s.z[b] - s.z[a]);
    const Vec3 d2(s.x[c] - s.x[b], s.y[c] - s.y[b], s.z[c] - s.z[b]);
    const double l1 = d1.norm(), l2 = d2.norm();
    Vec3 fa = Vec3::Zero(), fc = Vec3::Zero();
    if (l1 > 1e-12 && l2 > 1e-12) {
      const Vec3 t1 = d1 / l1, t2 = d2 / l2, r = t2 - t1;
      fa = (-as.stiffness[k] / l1) * (r - t1 * t1.dot(r));
      fc = (-as.stiffness[k] / l2) * (r - t2 * t2.dot(r));
    }
    const Vec3 fb = -fa - fc;
    const std::size_t slot = 3 * std::size_t(k);
    out.fx[slot] = fa.x(), out.fy[slot] = fa.y(), out.fz[slot] = fa.z();
    out.fx[slot + 1] = fb.x(), out.fy[slot + 1] = fb.y(), out.fz[slot + 1] = fb.z();
    out.fx[slot + 2] = fc.x(), out.fy[slot + 2] = fc.y(), out.fz[slot + 2] = fc.z();
  }
}

}  // namespace

// Pass 2. Gravity m g, linear air drag -drag * area * v, and the particle's springs in order.
void gather_forces(const Model& m, const State& s, StepContext& ctx) {
  const double gx = ctx.in.gravity.x(), gy = ctx.in.gravity.y(), gz = ctx.in.gravity.z();
  const double drag = ctx.in.drag;
  const std::int32_t* __restrict offset = ctx.adjacency_offset.data();
  const std::int32_t* __restrict adj = ctx.adjacency.data();
  const double *__restrict sfx = ctx.spring_fx.data(), *__restrict sfy = ctx.spring_fy.data(),
               *__restrict sfz = ctx.spring_fz.data();
  const std::ptrdiff_t n = std::ptrdiff_t(m.particle_count);
#pragma omp parallel for schedule(static) \
    num_threads(ctx.in.threads) if (std::size_t(n) > kParallelGrain)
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
    for (const ElementForces* el : {&ctx.hinge_forces, &ctx.angle_forces})
      for (std::int32_t k = el->offset[i]; k < el->offset[i + 1]; ++k) {
        const std::int32_t slot = el->slot[k];
        fx += el->fx[slot];
        fy += el->fy[slot];
        fz += el->fz[slot];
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
  compute_hinge_forces(model.hinges, state, ctx);
  compute_angle_forces(model.angles, state, ctx);
  gather_forces(model, state, ctx);
  ctx.have_forces = true;
}

}  // namespace drape
