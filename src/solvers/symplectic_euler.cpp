// The report's integrator: semi-implicit (symplectic) Euler,
//   v(t+h) = v(t) + h a(t),   x(t+h) = x(t) + h v(t+h).
// The position update uses the new velocity; that is what keeps the energy of an undamped
// system bounded (it conserves a modified energy) where explicit Euler's grows.
#include "solvers/symplectic_euler.h"

namespace drape {

void SymplecticEuler::advance(const Model& model, State& s, StepContext& ctx) {
  compute_forces(model, s, ctx);
  const double h = ctx.dt;
  // Restrict-qualified views: the arrays never overlap, so the loop vectorises.
  double* __restrict x = s.x.data(), * __restrict y = s.y.data(), * __restrict z = s.z.data();
  double* __restrict vx = s.vx.data(), * __restrict vy = s.vy.data(), * __restrict vz = s.vz.data();
  const double *__restrict fx = ctx.fx.data(), *__restrict fy = ctx.fy.data(),
                           *__restrict fz = ctx.fz.data(), *__restrict w = s.inv_mass.data();
  const std::ptrdiff_t n = std::ptrdiff_t(model.particle_count);
#pragma omp parallel for simd schedule(static) \
    num_threads(ctx.threads) if (model.particle_count > kParallelGrain)
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    const double hw = h * w[i];
    vx[i] += hw * fx[i];
    vy[i] += hw * fy[i];
    vz[i] += hw * fz[i];
    x[i] += h * vx[i];
    y[i] += h * vy[i];
    z[i] += h * vz[i];
  }
}

}  // namespace drape
