// Extended position-based dynamics (Macklin, Mueller & Chentanez 2016, "XPBD: position-based
// simulation of compliant constrained dynamics"), with small steps and one iteration each by
// default (Macklin et al. 2019, "Small steps in physics simulation").
//
// Every spring is a distance constraint C = |x_a - x_b| - l with compliance alpha = 1/k (m/N),
// taken from the same material mapping as the force-based solvers, so the same scene means the
// same cloth; bending is the report's skip-one springs as distance constraints. Each step:
//   predict  v += h g (drag implicit), x_prev = x, x += h v
//   solve    `iterations` sweeps over the constraint colours (lambda reset each step, eq. 18)
//            then contact constraints with position-level Coulomb friction (Macklin et al. 2014)
//   update   v = (x - x_prev) / h
//   damp     each spring's relative velocity along it, by backward Euler of -c v_rel
// Damping is a velocity pass rather than the XPBD damping term (eq. 26): that term multiplies
// the static error of a finite step by (1 + gamma), gamma = c / (k h), which for well-damped
// cloth at small steps is large (a chain that should stretch 0.206 m stretched 0.214 m).
// The colours are built at bake time (greedy graph colouring): no two constraints of a colour
// share a particle, so a colour is solved in parallel and the result is the same whatever the
// thread count. At rest the iteration's fixed point gives each spring the force
// k C / (1 + k h^2 w): within (omega h)^2 of Hooke's law, which is what separates XPBD from
// plain PBD, whose stiffness depends on the iteration count.
#include "solvers/xpbd.h"

#include "collision/collider.h"

#include <cmath>

namespace drape {

void Xpbd::prepare(const Model& model, StepContext&) {
  const std::size_t n = model.particle_count, e = model.springs.size();
  // Greedy colouring in spring order; a particle's used colours are a 64-bit mask. Springs that
  // find no free colour below 64 go to a last colour solved serially.
  std::vector<std::uint64_t> used(n, 0);
  std::vector<int> colour(e, 0);
  int colours = 0;
  constexpr int kSerial = 64;
  for (std::size_t k = 0; k < e; ++k) {
    const std::uint64_t busy =
        used[std::size_t(model.springs.a[k])] | used[std::size_t(model.springs.b[k])];
    int c = 0;
    while (c < kSerial && (busy >> c) & 1u) ++c;
    colour[k] = c;
    if (c < kSerial) {
      used[std::size_t(model.springs.a[k])] |= std::uint64_t(1) << c;
      used[std::size_t(model.springs.b[k])] |= std::uint64_t(1) << c;
    }
    colours = std::max(colours, c + 1);
  }
  colour_offset_.assign(std::size_t(colours) + 1, 0);
  for (int c : colour) ++colour_offset_[std::size_t(c) + 1];
  for (int c = 0; c < colours; ++c)
    colour_offset_[std::size_t(c) + 1] += colour_offset_[std::size_t(c)];
  order_.assign(e, 0);
  std::vector<std::int32_t> fill(colour_offset_.begin(), colour_offset_.end() - 1);
  for (std::size_t k = 0; k < e; ++k)
    order_[std::size_t(fill[std::size_t(colour[k])]++)] = std::int32_t(k);
  serial_colour_ = colours > kSerial ? kSerial : -1;
  lambda_.assign(e, 0.0);
  alpha_.assign(e, 0.0);
  compliance_dt_ = -1.0;
  for (auto* v : {&px_, &py_, &pz_}) v->assign(n, 0.0);
}

// One distance constraint, eq. 18.
void Xpbd::solve_spring(const Model& m, State& s, std::int32_t e) {
  const double alpha = alpha_[e];  // alpha~ = alpha / h^2 = 1 / (k h^2), 0 = inextensible
  if (alpha < 0.0) return;         // torn, or no stiffness for this kind
  const std::int32_t a = m.springs.a[e], b = m.springs.b[e];
  const double wa = s.inv_mass[a], wb = s.inv_mass[b];
  if (wa + wb == 0.0) return;
  const double dx = s.x[a] - s.x[b], dy = s.y[a] - s.y[b], dz = s.z[a] - s.z[b];
  const double len = std::sqrt(dx * dx + dy * dy + dz * dz);
  if (len < 1e-12) return;
  const double c = len - m.springs.rest[e];
  const double dl = (-c - alpha * lambda_[e]) / (wa + wb + alpha);
  lambda_[e] += dl;
  const double g = dl / len;  // dl * u = g * d: one division for the direction and the step
  s.x[a] += wa * g * dx, s.y[a] += wa * g * dy, s.z[a] += wa * g * dz;
  s.x[b] -= wb * g * dx, s.y[b] -= wb * g * dy, s.z[b] -= wb * g * dz;
}

// Backward Euler of the spring's damping force on its two ends alone: the relative velocity
// along the spring is multiplied by 1 / (1 + c h (w_a + w_b)), stable for any c and h.
void Xpbd::damp_spring(const Model& m, State& s, std::int32_t e, double h) {
  const double c = s.damping[e];
  if (c <= 0.0) return;
  const std::int32_t a = m.springs.a[e], b = m.springs.b[e];
  const double w = s.inv_mass[a] + s.inv_mass[b];
  if (w == 0.0) return;
  const double dx = s.x[a] - s.x[b], dy = s.y[a] - s.y[b], dz = s.z[a] - s.z[b];
  const double len2 = dx * dx + dy * dy + dz * dz;
  if (len2 < 1e-24) return;
  // With d unnormalised, (v_rel . d) d / |d|^2 is the relative velocity along the spring: no
  // square root needed.
  const double rel = (s.vx[a] - s.vx[b]) * dx + (s.vy[a] - s.vy[b]) * dy + (s.vz[a] - s.vz[b]) * dz;
  const double p = -rel * c * h / ((1.0 + c * h * w) * len2);
  s.vx[a] += s.inv_mass[a] * p * dx, s.vy[a] += s.inv_mass[a] * p * dy,
      s.vz[a] += s.inv_mass[a] * p * dz;
  s.vx[b] -= s.inv_mass[b] * p * dx, s.vy[b] -= s.inv_mass[b] * p * dy,
      s.vz[b] -= s.inv_mass[b] * p * dz;
}

// alpha~ = 1 / (k h^2) per spring, recomputed only when dt changes or a spring tears (k = 0,
// marked -1); k = inf gives 0, an inextensible constraint.
void Xpbd::refresh_compliance(const State& s, double h) {
  if (h == compliance_dt_ && s.broken_count == compliance_broken_) return;
  for (std::size_t e = 0; e < alpha_.size(); ++e)
    alpha_[e] = s.stiffness[e] > 0.0 ? 1.0 / (s.stiffness[e] * h * h) : -1.0;
  compliance_dt_ = h;
  compliance_broken_ = s.broken_count;
}

void Xpbd::predict(const Model& m, State& s, const StepContext& ctx) {
  const double h = ctx.dt, gx = ctx.gravity.x(), gy = ctx.gravity.y(), gz = ctx.gravity.z();
  const std::ptrdiff_t n = std::ptrdiff_t(m.particle_count);
#pragma omp parallel for schedule(static) \
    num_threads(ctx.threads) if (std::size_t(n) > kParallelGrain)
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    if (s.inv_mass[i] > 0.0) {
      const double keep = 1.0 / (1.0 + h * ctx.drag * m.area[i] * s.inv_mass[i]);  // implicit drag
      s.vx[i] = keep * s.vx[i] + h * gx;
      s.vy[i] = keep * s.vy[i] + h * gy;
      s.vz[i] = keep * s.vz[i] + h * gz;
    }
    px_[i] = s.x[i], py_[i] = s.y[i], pz_[i] = s.z[i];
    s.x[i] += h * s.vx[i];
    s.y[i] += h * s.vy[i];
    s.z[i] += h * s.vz[i];
  }
}

template <class Kernel>
void Xpbd::for_each_colour(const StepContext& ctx, Kernel kernel) const {
  const std::size_t colours = colour_offset_.size() - 1;
  for (std::size_t c = 0; c < colours; ++c) {
    const std::ptrdiff_t begin = colour_offset_[c], end = colour_offset_[c + 1];
    const bool parallel = int(c) != serial_colour_ && std::size_t(end - begin) > kParallelGrain;
#pragma omp parallel for schedule(static) num_threads(ctx.threads) if (parallel)
    for (std::ptrdiff_t k = begin; k < end; ++k) kernel(order_[std::size_t(k)]);
  }
}

// Contacts as position constraints: push out to the offset surface, then Coulomb friction on
// the step's tangential displacement, capped by mu times the normal correction.
void Xpbd::solve_contacts(State& s, const StepContext& ctx) {
  if (!ctx.colliders || ctx.colliders->empty()) return;
  const std::ptrdiff_t n = std::ptrdiff_t(s.x.size());
#pragma omp parallel for schedule(static) \
    num_threads(ctx.threads) if (std::size_t(n) > kParallelGrain)
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    if (s.inv_mass[i] == 0.0) continue;
    for (const ColliderSettings& c : *ctx.colliders) {
      const detail::ContactQuery q = detail::collider_query(c, s.x[i], s.y[i], s.z[i]);
      if (q.phi >= 0.0) continue;
      s.x[i] -= q.phi * q.nx, s.y[i] -= q.phi * q.ny, s.z[i] -= q.phi * q.nz;
      const double mx = s.x[i] - px_[i], my = s.y[i] - py_[i], mz = s.z[i] - pz_[i];
      const double mn = mx * q.nx + my * q.ny + mz * q.nz;
      const double tx = mx - mn * q.nx, ty = my - mn * q.ny, tz = mz - mn * q.nz;
      const double slide = std::sqrt(tx * tx + ty * ty + tz * tz);
      if (slide <= 0.0) continue;
      const double keep = std::max(0.0, 1.0 - c.friction * (-q.phi) / slide);
      s.x[i] -= (1.0 - keep) * tx, s.y[i] -= (1.0 - keep) * ty, s.z[i] -= (1.0 - keep) * tz;
    }
  }
}

void Xpbd::advance(const Model& m, State& s, StepContext& ctx) {
  refresh_compliance(s, ctx.dt);
  predict(m, s, ctx);
  std::fill(lambda_.begin(), lambda_.end(), 0.0);
  for (int it = 0; it < ctx.iterations; ++it) {
    for_each_colour(ctx, [&](std::int32_t e) { solve_spring(m, s, e); });
    solve_contacts(s, ctx);
  }
  ctx.solver_iterations += ctx.iterations;
  const double inv_h = 1.0 / ctx.dt;
  const std::ptrdiff_t n = std::ptrdiff_t(m.particle_count);
#pragma omp parallel for schedule(static) \
    num_threads(ctx.threads) if (std::size_t(n) > kParallelGrain)
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    if (s.inv_mass[i] == 0.0) continue;  // scripted particles keep their scripted velocity
    s.vx[i] = (s.x[i] - px_[i]) * inv_h;
    s.vy[i] = (s.y[i] - py_[i]) * inv_h;
    s.vz[i] = (s.z[i] - pz_[i]) * inv_h;
  }
  for_each_colour(ctx, [&](std::int32_t e) { damp_spring(m, s, e, ctx.dt); });
  // Tearing reads spring lengths and tensions: the constraint forces of this step, only when
  // they are needed.
  if (ctx.need_spring_lengths)
    evaluate_forces(m, s, ctx);
  else
    ctx.have_forces = false;
}

// The constraint force of spring e on its end a is grad C_a lambda / h^2 = u lambda / h^2
// (Macklin et al. 2016, eq. 9 and section 4), so its tension is -lambda / h^2. Unlike k (L - l)
// this is defined for inextensible constraints too.
void Xpbd::evaluate_forces(const Model& m, const State& s, StepContext& ctx) {
  const double inv_h2 = 1.0 / (ctx.dt * ctx.dt);
  const std::ptrdiff_t ne = std::ptrdiff_t(m.springs.size());
#pragma omp parallel for schedule(static) \
    num_threads(ctx.threads) if (std::size_t(ne) > kParallelGrain)
  for (std::ptrdiff_t e = 0; e < ne; ++e) {
    const std::int32_t a = m.springs.a[e], b = m.springs.b[e];
    const double dx = s.x[a] - s.x[b], dy = s.y[a] - s.y[b], dz = s.z[a] - s.z[b];
    const double len = std::sqrt(dx * dx + dy * dy + dz * dz);
    const double inv = len > 1e-12 ? 1.0 / len : 0.0;
    const double f = lambda_[e] * inv_h2;  // along u, on end a
    ctx.spring_length[e] = len;
    ctx.spring_tension[e] = -f;
    ctx.spring_fx[e] = f * dx * inv;
    ctx.spring_fy[e] = f * dy * inv;
    ctx.spring_fz[e] = f * dz * inv;
  }
  gather_forces(m, s, ctx);
  ctx.have_forces = true;
}

}  // namespace drape
