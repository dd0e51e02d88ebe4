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
#include "model/angle_spring.h"
#include "model/dihedral.h"

#include <cmath>

namespace drape {

namespace {

// Greedy colouring in item order; a particle's used colours are a 64-bit mask. Items that find
// no free colour below 64 go to a last colour, solved serially. `vertices(k, out)` writes the
// particles of item k and returns how many.
template <class Vertices>
Xpbd::Colouring colour_greedy(std::size_t particles, std::size_t items, Vertices vertices) {
  std::vector<std::uint64_t> used(particles, 0);
  std::vector<int> colour(items, 0);
  int colours = 0;
  constexpr int kSerial = 64;
  std::int32_t v[4];
  for (std::size_t k = 0; k < items; ++k) {
    const int nv = vertices(k, v);
    std::uint64_t busy = 0;
    for (int j = 0; j < nv; ++j) busy |= used[std::size_t(v[j])];
    int c = 0;
    while (c < kSerial && (busy >> c) & 1u) ++c;
    colour[k] = c;
    if (c < kSerial)
      for (int j = 0; j < nv; ++j) used[std::size_t(v[j])] |= std::uint64_t(1) << c;
    colours = std::max(colours, c + 1);
  }
  Xpbd::Colouring out;
  out.offset.assign(std::size_t(colours) + 1, 0);
  for (int c : colour) ++out.offset[std::size_t(c) + 1];
  for (int c = 0; c < colours; ++c) out.offset[std::size_t(c) + 1] += out.offset[std::size_t(c)];
  out.order.assign(items, 0);
  std::vector<std::int32_t> fill(out.offset.begin(), out.offset.end() - 1);
  for (std::size_t k = 0; k < items; ++k)
    out.order[std::size_t(fill[std::size_t(colour[k])]++)] = std::int32_t(k);
  out.serial = colours > kSerial ? kSerial : -1;
  return out;
}

}  // namespace

void Xpbd::prepare(const Model& model, StepContext&) {
  const std::size_t n = model.particle_count, e = model.springs.size(), nh = model.hinges.size();
  springs_ = colour_greedy(n, e, [&](std::size_t k, std::int32_t* v) {
    v[0] = model.springs.a[k], v[1] = model.springs.b[k];
    return 2;
  });
  hinges_ = colour_greedy(n, nh, [&](std::size_t k, std::int32_t* v) {
    v[0] = model.hinges.a[k], v[1] = model.hinges.b[k], v[2] = model.hinges.c[k],
    v[3] = model.hinges.d[k];
    return 4;
  });
  angles_ = colour_greedy(n, model.angles.size(), [&](std::size_t k, std::int32_t* v) {
    v[0] = model.angles.a[k], v[1] = model.angles.b[k], v[2] = model.angles.c[k];
    return 3;
  });
  angle_lambda_.assign(3 * model.angles.size(), 0.0);
  lambda_.assign(e, 0.0);
  alpha_.assign(e, 0.0);
  hinge_lambda_.assign(nh, 0.0);
  hinge_alpha_.assign(nh, 0.0);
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

// The bending constraint C = theta - theta0 of a hinge, with compliance 1/k (Macklin et al.
// 2016, eq. 18 with the gradient of model/dihedral.h).
void Xpbd::solve_hinge(const Model& m, State& s, std::int32_t h) {
  const double alpha = hinge_alpha_[h];
  if (alpha < 0.0) return;
  const std::int32_t v[4] = {m.hinges.a[h], m.hinges.b[h], m.hinges.c[h], m.hinges.d[h]};
  Vec3 x[4], g[4];
  for (int k = 0; k < 4; ++k) x[k] = Vec3(s.x[v[k]], s.y[v[k]], s.z[v[k]]);
  double theta = 0.0;
  if (!detail::dihedral(x[0], x[1], x[2], x[3], theta, g)) return;
  double w = 0.0;
  for (int k = 0; k < 4; ++k) w += s.inv_mass[v[k]] * g[k].squaredNorm();
  if (w == 0.0) return;
  const double dl = (-(theta - m.hinges.rest_angle[h]) - alpha * hinge_lambda_[h]) / (w + alpha);
  hinge_lambda_[h] += dl;
  for (int k = 0; k < 4; ++k) {
    const double step = s.inv_mass[v[k]] * dl;
    s.x[v[k]] += step * g[k].x(), s.y[v[k]] += step * g[k].y(), s.z[v[k]] += step * g[k].z();
  }
}

// An angle spring as three scalar constraints, the components of r = t2 - t1, each with
// compliance 1/k and its own multiplier, solved one after the other (Gauss-Seidel).
void Xpbd::solve_angle(const Model& m, State& s, std::int32_t k, double h) {
  const double stiffness = m.angles.stiffness[k];
  if (!(stiffness > 0.0)) return;
  const double alpha = 1.0 / (stiffness * h * h);
  const std::int32_t v[3] = {m.angles.a[k], m.angles.b[k], m.angles.c[k]};
  const double w[3] = {s.inv_mass[v[0]], s.inv_mass[v[1]], s.inv_mass[v[2]]};
  if (w[0] + w[1] + w[2] == 0.0) return;
  for (int axis = 0; axis < 3; ++axis) {
    auto at = [&s](std::int32_t i) { return Vec3(s.x[i], s.y[i], s.z[i]); };
    Vec3 r;
    Eigen::Matrix3d p1, p2;
    if (!detail::angle_spring(at(v[0]), at(v[1]), at(v[2]), r, p1, p2)) return;
    const Vec3 g[3] = {p1.row(axis).transpose(), -(p1 + p2).row(axis).transpose(),
                       p2.row(axis).transpose()};
    const double wsum =
        w[0] * g[0].squaredNorm() + w[1] * g[1].squaredNorm() + w[2] * g[2].squaredNorm();
    double& lambda = angle_lambda_[3 * std::size_t(k) + std::size_t(axis)];
    const double dl = (-r[axis] - alpha * lambda) / (wsum + alpha);
    lambda += dl;
    for (int j = 0; j < 3; ++j) {
      const double step = w[j] * dl;
      s.x[v[j]] += step * g[j].x(), s.y[v[j]] += step * g[j].y(), s.z[v[j]] += step * g[j].z();
    }
  }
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
void Xpbd::refresh_compliance(const Model& m, const State& s, double h) {
  if (h == compliance_dt_ && s.broken_count == compliance_broken_) return;
  for (std::size_t e = 0; e < alpha_.size(); ++e)
    alpha_[e] = s.stiffness[e] > 0.0 ? 1.0 / (s.stiffness[e] * h * h) : -1.0;
  for (std::size_t k = 0; k < hinge_alpha_.size(); ++k)
    hinge_alpha_[k] = m.hinges.stiffness[k] > 0.0 ? 1.0 / (m.hinges.stiffness[k] * h * h) : -1.0;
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
void Xpbd::for_each_colour(const Colouring& groups, const StepContext& ctx, Kernel kernel) const {
  const std::size_t colours = groups.offset.size() - 1;
  for (std::size_t c = 0; c < colours; ++c) {
    const std::ptrdiff_t begin = groups.offset[c], end = groups.offset[c + 1];
    const bool parallel = int(c) != groups.serial && std::size_t(end - begin) > kParallelGrain;
#pragma omp parallel for schedule(static) num_threads(ctx.threads) if (parallel)
    for (std::ptrdiff_t k = begin; k < end; ++k) kernel(groups.order[std::size_t(k)]);
  }
}

// Contacts as position constraints: push out to the offset surface, then Coulomb friction on
// the step's tangential displacement relative to the collider's surface: undone while within
// mu_s times the normal correction (static), else shortened by mu_k times it.
void Xpbd::solve_contacts(State& s, const StepContext& ctx) {
  if (!ctx.colliders || ctx.colliders->empty()) return;
  const detail::ColliderSet& colliders = *ctx.colliders;
  const double h = ctx.dt;
  const std::ptrdiff_t n = std::ptrdiff_t(s.x.size());
#pragma omp parallel for schedule(static) \
    num_threads(ctx.threads) if (std::size_t(n) > kParallelGrain)
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    if (s.inv_mass[i] == 0.0) continue;
    for (std::size_t c = 0; c < colliders.size(); ++c) {
      const detail::ContactQuery q = colliders.query(c, Vec3(s.x[i], s.y[i], s.z[i]));
      if (q.phi >= 0.0) continue;
      const Vec3& nn = q.normal;
      s.x[i] -= q.phi * nn.x(), s.y[i] -= q.phi * nn.y(), s.z[i] -= q.phi * nn.z();
      const Vec3 m = Vec3(s.x[i] - px_[i], s.y[i] - py_[i], s.z[i] - pz_[i]) - h * q.velocity;
      const Vec3 t = m - m.dot(nn) * nn;
      const double slide = t.norm();
      if (slide <= 0.0) continue;
      const ColliderSettings& cs = colliders[c].settings();
      const double undo = slide <= cs.static_friction * (-q.phi)
                              ? 1.0
                              : std::min(1.0, cs.friction * (-q.phi) / slide);
      s.x[i] -= undo * t.x(), s.y[i] -= undo * t.y(), s.z[i] -= undo * t.z();
    }
  }
}

void Xpbd::advance(const Model& m, State& s, StepContext& ctx) {
  refresh_compliance(m, s, ctx.dt);
  predict(m, s, ctx);
  std::fill(lambda_.begin(), lambda_.end(), 0.0);
  std::fill(hinge_lambda_.begin(), hinge_lambda_.end(), 0.0);
  std::fill(angle_lambda_.begin(), angle_lambda_.end(), 0.0);
  for (int it = 0; it < ctx.iterations; ++it) {
    for_each_colour(springs_, ctx, [&](std::int32_t e) { solve_spring(m, s, e); });
    for_each_colour(hinges_, ctx, [&](std::int32_t h) { solve_hinge(m, s, h); });
    for_each_colour(angles_, ctx, [&](std::int32_t k) { solve_angle(m, s, k, ctx.dt); });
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
  for_each_colour(springs_, ctx, [&](std::int32_t e) { damp_spring(m, s, e, ctx.dt); });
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
  // A hinge's constraint force on vertex i is (d theta/d x_i) lambda / h^2, likewise.
  const std::ptrdiff_t nh = std::ptrdiff_t(m.hinges.size());
#pragma omp parallel for schedule(static) \
    num_threads(ctx.threads) if (std::size_t(nh) > kParallelGrain)
  for (std::ptrdiff_t h = 0; h < nh; ++h) {
    const std::int32_t v[4] = {m.hinges.a[h], m.hinges.b[h], m.hinges.c[h], m.hinges.d[h]};
    Vec3 x[4], g[4];
    for (int k = 0; k < 4; ++k) x[k] = Vec3(s.x[v[k]], s.y[v[k]], s.z[v[k]]);
    double theta = 0.0;
    const double f =
        detail::dihedral(x[0], x[1], x[2], x[3], theta, g) ? hinge_lambda_[h] * inv_h2 : 0.0;
    for (int k = 0; k < 4; ++k) {
      const std::size_t slot = 4 * std::size_t(h) + std::size_t(k);
      ctx.hinge_forces.fx[slot] = f * g[k].x();
      ctx.hinge_forces.fy[slot] = f * g[k].y();
      ctx.hinge_forces.fz[slot] = f * g[k].z();
    }
  }
  // An angle spring's force on its vertex j is J_j^T lambda / h^2 (J symmetric per block).
  const std::ptrdiff_t na = std::ptrdiff_t(m.angles.size());
#pragma omp parallel for schedule(static) \
    num_threads(ctx.threads) if (std::size_t(na) > kParallelGrain)
  for (std::ptrdiff_t k = 0; k < na; ++k) {
    const std::int32_t v[3] = {m.angles.a[k], m.angles.b[k], m.angles.c[k]};
    auto at = [&s](std::int32_t i) { return Vec3(s.x[i], s.y[i], s.z[i]); };
    Vec3 r;
    Eigen::Matrix3d p1, p2;
    Vec3 f[3] = {Vec3::Zero(), Vec3::Zero(), Vec3::Zero()};
    if (detail::angle_spring(at(v[0]), at(v[1]), at(v[2]), r, p1, p2)) {
      const Vec3 l(angle_lambda_[3 * std::size_t(k)], angle_lambda_[3 * std::size_t(k) + 1],
                   angle_lambda_[3 * std::size_t(k) + 2]);
      f[0] = p1 * l * inv_h2;
      f[2] = p2 * l * inv_h2;
      f[1] = -f[0] - f[2];
    }
    for (int j = 0; j < 3; ++j) {
      const std::size_t slot = 3 * std::size_t(k) + std::size_t(j);
      ctx.angle_forces.fx[slot] = f[j].x();
      ctx.angle_forces.fy[slot] = f[j].y();
      ctx.angle_forces.fz[slot] = f[j].z();
    }
  }
  gather_forces(m, s, ctx);
  ctx.have_forces = true;
}

}  // namespace drape
