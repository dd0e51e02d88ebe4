// The report's integrator: semi-implicit (symplectic) Euler,
//   v(t+h) = v(t) + h a(t),   x(t+h) = x(t) + h v(t+h).
// The position update uses the new velocity; that is what keeps the energy of an undamped
// system bounded (it conserves a modified energy) where explicit Euler's grows.
#include "solvers/symplectic_euler.h"

namespace drape {

void SymplecticEuler::advance(const Model& model, State& s, StepContext& ctx) {
  compute_forces(model, s, ctx);
  const double h = ctx.in.dt;
  const ParticleViews p(s, ctx);
#pragma omp parallel for simd schedule(static) \
    num_threads(ctx.in.threads) if (model.particle_count > kParallelGrain)
  for (std::ptrdiff_t i = 0; i < p.count; ++i) {
    const double hw = h * p.inv_mass[i];
    p.vx[i] += hw * p.fx[i];
    p.vy[i] += hw * p.fy[i];
    p.vz[i] += hw * p.fz[i];
    p.x[i] += h * p.vx[i];
    p.y[i] += h * p.vy[i];
    p.z[i] += h * p.vz[i];
  }
}

}  // namespace drape
