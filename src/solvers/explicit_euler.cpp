// Forward (explicit) Euler: x(t+h) = x(t) + h v(t), v(t+h) = v(t) + h a(t). First order and not
// symplectic: an undamped oscillator gains energy by a factor (1 + (w h)^2) per step. Kept for
// comparison; the report chose symplectic Euler for that reason.
#include "solvers/explicit_euler.h"

namespace drape {

void ExplicitEuler::advance(const Model& model, State& s, StepContext& ctx) {
  compute_forces(model, s, ctx);
  const double h = ctx.dt;
  double* __restrict x = s.x.data(), * __restrict y = s.y.data(), * __restrict z = s.z.data();
  double* __restrict vx = s.vx.data(), * __restrict vy = s.vy.data(), * __restrict vz = s.vz.data();
  const double *__restrict fx = ctx.fx.data(), *__restrict fy = ctx.fy.data(),
                           *__restrict fz = ctx.fz.data(), *__restrict w = s.inv_mass.data();
  const std::ptrdiff_t n = std::ptrdiff_t(model.particle_count);
#pragma omp parallel for simd schedule(static) \
    num_threads(ctx.threads) if (model.particle_count > kParallelGrain)
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    const double hw = h * w[i];
    x[i] += h * vx[i];
    y[i] += h * vy[i];
    z[i] += h * vz[i];
    vx[i] += hw * fx[i];
    vy[i] += hw * fy[i];
    vz[i] += hw * fz[i];
  }
}

}  // namespace drape
