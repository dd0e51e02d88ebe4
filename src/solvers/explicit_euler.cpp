// Forward (explicit) Euler: x(t+h) = x(t) + h v(t), v(t+h) = v(t) + h a(t). First order and not
// symplectic: an undamped oscillator gains energy by a factor (1 + (w h)^2) per step. Kept for
// comparison; the report chose symplectic Euler for that reason.
#include "solvers/explicit_euler.h"

namespace drape {

void ExplicitEuler::advance(const Model& model, State& s, StepContext& ctx) {
  compute_forces(model, s, ctx);
  const double h = ctx.in.dt;
  const ParticleViews p(s, ctx);
#pragma omp parallel for simd schedule(static) \
    num_threads(ctx.in.threads) if (model.particle_count > kParallelGrain)
  for (std::ptrdiff_t i = 0; i < p.count; ++i) {
    const double hw = h * p.inv_mass[i];
    p.x[i] += h * p.vx[i];
    p.y[i] += h * p.vy[i];
    p.z[i] += h * p.vz[i];
    p.vx[i] += hw * p.fx[i];
    p.vy[i] += hw * p.fy[i];
    p.vz[i] += hw * p.fz[i];
  }
}

}  // namespace drape
