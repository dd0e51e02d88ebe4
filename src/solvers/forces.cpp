#include "solvers/solver.h"

#include <cmath>

namespace drape {

void StepContext::allocate(const Model& model) {
  fx.assign(model.particle_count, 0.0);
  fy.assign(model.particle_count, 0.0);
  fz.assign(model.particle_count, 0.0);
  spring_length.assign(model.springs.size(), 0.0);
  have_forces = false;
}

namespace {

// Gravity m g and linear air drag -drag * area * v on every particle.
void external_forces(const Model& m, const State& s, StepContext& ctx) {
  const double gx = ctx.gravity.x(), gy = ctx.gravity.y(), gz = ctx.gravity.z();
  const double drag = ctx.drag;
  for (std::size_t i = 0; i < m.particle_count; ++i) {
    const double mass = m.mass[i], c = drag * m.area[i];
    ctx.fx[i] = mass * gx - c * s.vx[i];
    ctx.fy[i] = mass * gy - c * s.vy[i];
    ctx.fz[i] = mass * gz - c * s.vz[i];
  }
}

// The report's Hooke spring F_ij = -k (|x_i - x_j| - l) u_ij, plus damping along the spring,
// -c ((v_i - v_j) . u_ij) u_ij, which removes relative motion along it and never across it.
void spring_forces(const Springs& sp, const State& s, StepContext& ctx) {
  const std::int32_t* a = sp.a.data();
  const std::int32_t* b = sp.b.data();
  const double* rest = sp.rest.data();
  const double* k = s.stiffness.data();
  const double* c = s.damping.data();
  double* length = ctx.spring_length.data();
  const std::size_t n = sp.size();
  for (std::size_t e = 0; e < n; ++e) {
    const std::int32_t i = a[e], j = b[e];
    const double dx = s.x[i] - s.x[j], dy = s.y[i] - s.y[j], dz = s.z[i] - s.z[j];
    const double len = std::sqrt(dx * dx + dy * dy + dz * dz);
    const double inv = len > 1e-12 ? 1.0 / len : 0.0;  // coincident ends: no direction, no force
    const double ux = dx * inv, uy = dy * inv, uz = dz * inv;
    const double closing = (s.vx[i] - s.vx[j]) * ux + (s.vy[i] - s.vy[j]) * uy + (s.vz[i] - s.vz[j]) * uz;
    const double f = -k[e] * (len - rest[e]) - c[e] * closing;  // along u, on particle i
    length[e] = len;
    ctx.fx[i] += f * ux;
    ctx.fy[i] += f * uy;
    ctx.fz[i] += f * uz;
    ctx.fx[j] -= f * ux;
    ctx.fy[j] -= f * uy;
    ctx.fz[j] -= f * uz;
  }
}

}  // namespace

void compute_forces(const Model& model, const State& state, StepContext& ctx) {
  external_forces(model, state, ctx);
  spring_forces(model.springs, state, ctx);
  ctx.have_forces = true;
}

}  // namespace drape
