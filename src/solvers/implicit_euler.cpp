// Backward Euler linearised once per step (Baraff & Witkin 1998, "Large steps in cloth
// simulation", eq. 16):
//   (M - h df/dv - h^2 df/dx) dv = h (f0 + h df/dx v0),   v = v0 + dv,   x += h v.
// The spring Jacobians come from spring_jacobian.h (clamped definite under compression, Choi &
// Ko 2002), so the matrix A is symmetric positive definite and conjugate gradients apply. A is
// never assembled: a product A p is one pass over the springs (each writes H_e (p_a - p_b), with
// H_e = h^2 K_e + h C_e its 3x3 block) and one pass over the particles that adds them up in a
// fixed order, as the force passes do, so the result does not depend on the thread count.
//
// Constraints enter through the filtered PCG of Baraff & Witkin (section 5.3): held particles
// (pins, scripted motion: inverse mass 0) get dv = 0 in all three directions; a particle touching
// a collider and pushed or moving into it gets its normal velocity set to zero and stays free in
// the tangent plane. Friction then uses the constraint's impulse (Coulomb cap as in collider.h).
#include "solvers/implicit_euler.h"

#include "collision/collider.h"
#include "solvers/spring_jacobian.h"

#include <cmath>

namespace drape {

namespace {

enum : std::uint8_t { kFree = 0, kFixed = 1, kContact = 2 };

// Sum of a[i] . b[i] in fixed chunks added in order: the same bits for any thread count.
double dot(const std::vector<Vec3>& a, const std::vector<Vec3>& b, std::vector<double>& partial,
           int threads) {
  constexpr std::ptrdiff_t kChunk = 1024;
  const std::ptrdiff_t n = std::ptrdiff_t(a.size()), chunks = (n + kChunk - 1) / kChunk;
  partial.assign(std::size_t(chunks), 0.0);
#pragma omp parallel for schedule(static) num_threads(threads) if (chunks > 2)
  for (std::ptrdiff_t c = 0; c < chunks; ++c) {
    double sum = 0.0;
    for (std::ptrdiff_t i = c * kChunk; i < std::min(n, (c + 1) * kChunk); ++i)
      sum += a[i].dot(b[i]);
    partial[std::size_t(c)] = sum;
  }
  double total = 0.0;
  for (double p : partial) total += p;
  return total;
}

}  // namespace

void ImplicitEuler::prepare(const Model& model, StepContext&) {
  const std::size_t n = model.particle_count, e = model.springs.size();
  for (auto* v : {&hxx_, &hxy_, &hxz_, &hyy_, &hyz_, &hzz_}) v->assign(e, 0.0);
  spring_out_.assign(e, Vec3::Zero());
  for (auto* v : {&b_, &dv_, &r_, &c_, &q_, &s_, &normal_}) v->assign(n, Vec3::Zero());
  diag_.assign(n, 0.0);
  precond_.assign(n, Vec3::Zero());
  type_.assign(n, kFree);
}

void ImplicitEuler::filter(std::vector<Vec3>& v) const {
  const std::size_t n = v.size();
  for (std::size_t i = 0; i < n; ++i) {
    if (type_[i] == kFixed)
      v[i].setZero();
    else if (type_[i] == kContact)
      v[i] -= normal_[i].dot(v[i]) * normal_[i];
  }
}

// out_i = diag_i p_i + sum over springs of +-H_e (p_a - p_b).
void ImplicitEuler::multiply(const Model& m, const StepContext& ctx, const std::vector<Vec3>& p,
                             std::vector<Vec3>& out) {
  const std::ptrdiff_t ne = std::ptrdiff_t(m.springs.size()), np = std::ptrdiff_t(m.particle_count);
#pragma omp parallel for schedule(static) \
    num_threads(ctx.threads) if (std::size_t(ne) > kParallelGrain)
  for (std::ptrdiff_t e = 0; e < ne; ++e) {
    const Vec3 d = p[std::size_t(m.springs.a[e])] - p[std::size_t(m.springs.b[e])];
    spring_out_[e] = Vec3(hxx_[e] * d.x() + hxy_[e] * d.y() + hxz_[e] * d.z(),
                          hxy_[e] * d.x() + hyy_[e] * d.y() + hyz_[e] * d.z(),
                          hxz_[e] * d.x() + hyz_[e] * d.y() + hzz_[e] * d.z());
  }
  gather(ctx, p, out, np);
}

void ImplicitEuler::gather(const StepContext& ctx, const std::vector<Vec3>& p,
                           std::vector<Vec3>& out, std::ptrdiff_t np) const {
#pragma omp parallel for schedule(static) \
    num_threads(ctx.threads) if (std::size_t(np) > kParallelGrain)
  for (std::ptrdiff_t i = 0; i < np; ++i) {
    Vec3 sum = diag_[i] * p[i];
    for (std::int32_t k = ctx.adjacency_offset[i]; k < ctx.adjacency_offset[i + 1]; ++k) {
      const std::int32_t entry = ctx.adjacency[k];
      if (entry & 1)
        sum -= spring_out_[std::size_t(entry >> 1)];
      else
        sum += spring_out_[std::size_t(entry >> 1)];
    }
    out[i] = sum;
  }
}

// Blocks H_e = h^2 K_e + h C_e, the right-hand side h (f0 - h sum K_e (v0_a - v0_b)) and the
// Jacobi preconditioner.
void ImplicitEuler::assemble(const Model& m, const State& s, StepContext& ctx) {
  const double h = ctx.dt;
  const std::ptrdiff_t ne = std::ptrdiff_t(m.springs.size()), np = std::ptrdiff_t(m.particle_count);
#pragma omp parallel for schedule(static) \
    num_threads(ctx.threads) if (std::size_t(ne) > kParallelGrain)
  for (std::ptrdiff_t e = 0; e < ne; ++e) {
    const std::int32_t a = m.springs.a[e], b = m.springs.b[e];
    const Vec3 xa(s.x[a], s.y[a], s.z[a]), xb(s.x[b], s.y[b], s.z[b]);
    const Mat3 k = spring_stiffness_block(xa, xb, m.springs.rest[e], s.stiffness[e], true);
    const Mat3 hm = h * h * k + h * spring_damping_block(xa, xb, s.damping[e]);
    hxx_[e] = hm(0, 0), hxy_[e] = hm(0, 1), hxz_[e] = hm(0, 2);
    hyy_[e] = hm(1, 1), hyz_[e] = hm(1, 2), hzz_[e] = hm(2, 2);
    const Vec3 dv0(s.vx[a] - s.vx[b], s.vy[a] - s.vy[b], s.vz[a] - s.vz[b]);
    spring_out_[e] = -h * h * (k * dv0);  // h^2 df/dx v0, on end a
  }
#pragma omp parallel for schedule(static) \
    num_threads(ctx.threads) if (std::size_t(np) > kParallelGrain)
  for (std::ptrdiff_t i = 0; i < np; ++i) {
    diag_[i] = m.mass[i] + h * ctx.drag * m.area[i];
    Vec3 rhs = h * Vec3(ctx.fx[i], ctx.fy[i], ctx.fz[i]);
    Vec3 pre = Vec3::Constant(diag_[i]);
    for (std::int32_t k = ctx.adjacency_offset[i]; k < ctx.adjacency_offset[i + 1]; ++k) {
      const std::int32_t entry = ctx.adjacency[k], e = entry >> 1;
      rhs += (entry & 1) ? Vec3(-spring_out_[e]) : spring_out_[e];
      pre += Vec3(hxx_[e], hyy_[e], hzz_[e]);
    }
    b_[i] = rhs;
    precond_[i] = pre.cwiseInverse();
  }
}

// Which particles are held, and which touch a collider and are pushed or moving into it.
void ImplicitEuler::classify(const Model& m, const State& s, const StepContext& ctx) {
  constexpr double kTouching = 1e-6;  // m beyond the offset surface still counts as contact
  for (std::size_t i = 0; i < m.particle_count; ++i) {
    type_[i] = s.inv_mass[i] == 0.0 ? kFixed : kFree;
    if (type_[i] == kFixed || !ctx.colliders) continue;
    for (std::size_t c = 0; c < ctx.colliders->size(); ++c) {
      const detail::ContactQuery q =
          detail::collider_query((*ctx.colliders)[c], s.x[i], s.y[i], s.z[i]);
      if (q.phi > kTouching) continue;
      const Vec3 n(q.nx, q.ny, q.nz);
      const double vn = n.dot(Vec3(s.vx[i], s.vy[i], s.vz[i]));
      const double fn = n.dot(Vec3(ctx.fx[i], ctx.fy[i], ctx.fz[i]));
      if (vn > 0.0 || (vn == 0.0 && fn >= 0.0)) continue;  // leaving: no constraint
      type_[i] = kContact;
      normal_[i] = n;
      contact_friction_[i] = (*ctx.colliders)[c].friction;
      break;  // one contact constraint per particle; collide_all resolves the rest
    }
  }
}

void ImplicitEuler::advance(const Model& m, State& s, StepContext& ctx) {
  const std::size_t n = m.particle_count;
  if (contact_friction_.size() != n) contact_friction_.assign(n, 0.0);
  compute_forces(m, s, ctx);
  assemble(m, s, ctx);
  classify(m, s, ctx);

  // dv starts at the constraint values z: the normal velocity of a contact goes to 0.
  for (std::size_t i = 0; i < n; ++i) {
    dv_[i].setZero();
    if (type_[i] == kContact) {
      const Vec3 v(s.vx[i], s.vy[i], s.vz[i]);
      dv_[i] = -normal_[i].dot(v) * normal_[i];
    }
  }
  // Filtered PCG (Baraff & Witkin 1998, fig. 2).
  s_ = b_;
  filter(s_);
  for (std::size_t i = 0; i < n; ++i) s_[i] = precond_[i].cwiseProduct(s_[i]).eval();
  // delta0 = filter(b)^T P^-1 filter(b): s_ holds P^-1 filter(b), r_ is filter(b) here.
  r_ = b_;
  filter(r_);
  const double delta0 = dot(r_, s_, partial_, ctx.threads);
  multiply(m, ctx, dv_, q_);
  for (std::size_t i = 0; i < n; ++i) r_[i] = b_[i] - q_[i];
  filter(r_);
  for (std::size_t i = 0; i < n; ++i) c_[i] = precond_[i].cwiseProduct(r_[i]);
  filter(c_);
  double delta = dot(r_, c_, partial_, ctx.threads);
  const double tol2 = ctx.cg_tolerance * ctx.cg_tolerance;
  int it = 0;
  while (it < ctx.cg_max_iterations && delta > tol2 * delta0 && delta0 > 0.0) {
    multiply(m, ctx, c_, q_);
    filter(q_);
    const double cq = dot(c_, q_, partial_, ctx.threads);
    if (!(cq > 0.0)) break;
    const double alpha = delta / cq;
    for (std::size_t i = 0; i < n; ++i) {
      dv_[i] += alpha * c_[i];
      r_[i] -= alpha * q_[i];
      s_[i] = precond_[i].cwiseProduct(r_[i]);
    }
    const double previous = delta;
    delta = dot(r_, s_, partial_, ctx.threads);
    const double beta = delta / previous;
    for (std::size_t i = 0; i < n; ++i) c_[i] = s_[i] + beta * c_[i];
    filter(c_);
    ++it;
  }
  ctx.solver_iterations += it;
  ctx.solver_residual = delta0 > 0.0 ? std::sqrt(std::max(0.0, delta) / delta0) : 0.0;

  // The contact impulse along n is what the constraint removed: (A dv - b) . n, in kg m/s.
  multiply(m, ctx, dv_, q_);
  const double h = ctx.dt;
  for (std::size_t i = 0; i < n; ++i) {
    Vec3 v = Vec3(s.vx[i], s.vy[i], s.vz[i]) + dv_[i];
    if (type_[i] == kContact) {
      const double impulse = (q_[i] - b_[i]).dot(normal_[i]);
      const Vec3 vt = v - normal_[i].dot(v) * normal_[i];
      const double speed = vt.norm(), dvn = impulse / m.mass[i];
      if (impulse > 0.0 && speed > 0.0)
        v -= std::min(1.0, contact_friction_[i] * dvn / speed) * vt;  // Bridson et al. 2002
    }
    s.vx[i] = v.x(), s.vy[i] = v.y(), s.vz[i] = v.z();
    s.x[i] += h * v.x();
    s.y[i] += h * v.y();
    s.z[i] += h * v.z();
  }
}

}  // namespace drape
