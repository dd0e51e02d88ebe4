// The report's integrator: semi-implicit (symplectic) Euler,
//   v(t+h) = v(t) + h a(t),   x(t+h) = x(t) + h v(t+h).
// The position update uses the new velocity; that is what keeps the energy of an undamped
// system bounded (it conserves a modified energy) where explicit Euler's grows.
#include "solvers/symplectic_euler.h"

namespace drape {

void SymplecticEuler::advance(const Model& model, State& s, StepContext& ctx) {
  compute_forces(model, s, ctx);
  const double h = ctx.dt;
  const std::ptrdiff_t n = std::ptrdiff_t(model.particle_count);
#pragma omp parallel for schedule(static) \
    num_threads(ctx.threads) if (model.particle_count > kParallelGrain)
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    const double hw = h * s.inv_mass[i];
    s.vx[i] += hw * ctx.fx[i];
    s.vy[i] += hw * ctx.fy[i];
    s.vz[i] += hw * ctx.fz[i];
    s.x[i] += h * s.vx[i];
    s.y[i] += h * s.vy[i];
    s.z[i] += h * s.vz[i];
  }
}

}  // namespace drape
