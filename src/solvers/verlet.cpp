// Velocity Verlet (kick-drift-kick): v += h/2 a(x), x += h v, v += h/2 a(x'). Second order and
// symplectic for position-only forces; the force at the end of a step is reused at the start of
// the next, so a step costs one force evaluation. Damping and drag are evaluated with the
// half-step velocity, which keeps it explicit (and first order in the damping terms).
// (Position Verlet with a backward-difference velocity would be algebraically symplectic Euler.)
#include "solvers/verlet.h"

namespace drape {

namespace {

void kick(const Model& model, State& s, const StepContext& ctx, double h) {
  const std::ptrdiff_t n = std::ptrdiff_t(model.particle_count);
#pragma omp parallel for schedule(static) \
    num_threads(ctx.in.threads) if (model.particle_count > kParallelGrain)
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    const double hw = h * s.inv_mass[i];
    s.vx[i] += hw * ctx.fx[i];
    s.vy[i] += hw * ctx.fy[i];
    s.vz[i] += hw * ctx.fz[i];
  }
}

}  // namespace

void VelocityVerlet::advance(const Model& model, State& s, StepContext& ctx) {
  const double h = ctx.in.dt;
  if (!ctx.have_forces) compute_forces(model, s, ctx);
  kick(model, s, ctx, 0.5 * h);
  const std::ptrdiff_t n = std::ptrdiff_t(model.particle_count);
#pragma omp parallel for schedule(static) \
    num_threads(ctx.in.threads) if (model.particle_count > kParallelGrain)
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    s.x[i] += h * s.vx[i];
    s.y[i] += h * s.vy[i];
    s.z[i] += h * s.vz[i];
  }
  compute_forces(model, s, ctx);
  kick(model, s, ctx, 0.5 * h);
}

}  // namespace drape
