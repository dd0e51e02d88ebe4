// Forward (explicit) Euler: x(t+h) = x(t) + h v(t), v(t+h) = v(t) + h a(t). First order and not
// symplectic: an undamped oscillator gains energy by a factor (1 + (w h)^2) per step. Kept for
// comparison; the report chose symplectic Euler for that reason.
#include "solvers/explicit_euler.h"

namespace drape {

void ExplicitEuler::advance(const Model& model, State& s, StepContext& ctx) {
  compute_forces(model, s, ctx);
  const double h = ctx.dt;
  const std::ptrdiff_t n = std::ptrdiff_t(model.particle_count);
#pragma omp parallel for schedule(static) \
    num_threads(ctx.threads) if (model.particle_count > kParallelGrain)
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    const double hw = h * s.inv_mass[i];
    s.x[i] += h * s.vx[i];
    s.y[i] += h * s.vy[i];
    s.z[i] += h * s.vz[i];
    s.vx[i] += hw * ctx.fx[i];
    s.vy[i] += hw * ctx.fy[i];
    s.vz[i] += hw * ctx.fz[i];
  }
}

}  // namespace drape
