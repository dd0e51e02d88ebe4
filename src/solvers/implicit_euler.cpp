// Backward Euler linearised once per step (Baraff & Witkin 1998, "Large steps in cloth
// simulation", eq. 16):
//   (M - h df/dv - h^2 df/dx) dv = h (f0 + h df/dx v0),   v = v0 + dv,   x += h v.
// The spring Jacobians come from spring_jacobian.h (clamped definite under compression, Choi &
// Ko 2002), so the matrix A is symmetric positive definite and conjugate gradients apply. A is
// never assembled: a product A p is one pass over the springs (each writes H_e (p_a - p_b), with
// H_e = h^2 K_e + h C_e its 3x3 block) and one pass over the particles that adds them up in a
// fixed order, as the force passes do, so the result does not depend on the thread count.
//
// Angle springs add h^2 k J^T J with J = dr/dx (model/angle_spring.h), and bending hinges
// h^2 k g g^T, g = d theta/dx over their four vertices: in both, the Gauss-Newton part
// of the stiffness (the terms k (theta - theta0) d^2 theta/dx^2 and k r . d^2 r/dx^2 are dropped,
// as is usual for bending, because they are indefinite; the forces themselves are exact, so the
// rest state is unchanged and only the convergence towards it is affected).
//
// Constraints enter through the filtered PCG of Baraff & Witkin (section 5.3): held particles
// (pins, scripted motion: inverse mass 0) get dv = 0 in all three directions; a particle that
// would reach a collider within the step gets its normal velocity prescribed (see classify) and
// stays free in the tangent plane, where Coulomb friction acts inside the solve (add_friction).
#include "solvers/implicit_euler.h"

#include "collision/collider.h"
#include "model/angle_spring.h"
#include "model/dihedral.h"
#include "solvers/spring_jacobian.h"

#include <cmath>

namespace drape {

namespace {

constexpr double kTouching = 1e-6;  // m: contacts are particles this close to the surface
// Strain limiting (limit_strain): a step may leave a structural spring stretched by
// kStrainLimit of its rest length, or longer by kStrainRate h than it started it, whichever
// allows more: a sheet still reaches any static stretch its material gives (a strain rate of
// 12 %/s, so a hanging chain at 39 % gets there in about 3 s) and only a jump is cut; the
// Gauss-Seidel sweeps stop when no spring is longer than allowed by
// more than kLimitTolerance of it, or after kLimitPasses.
constexpr double kStrainLimit = 0.03;
constexpr double kStrainRate = 0.12;  // 1/s
constexpr double kLimitTolerance = 1e-3;
constexpr int kLimitPasses = 50;
// With the Cholesky preconditioner, a solve that takes more iterations than this refactors A
// for the next step (a fresh factor solves the unconstrained system in one).
constexpr int kRefactorAfter = 4;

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

void ImplicitEuler::prepare(const Model& model, const Kinematics&, StepContext&) {
  const std::size_t n = model.particle_count, e = model.springs.size();
  for (auto* v : {&hxx_, &hxy_, &hxz_, &hyy_, &hyz_, &hzz_}) v->assign(e, 0.0);
  spring_out_.assign(e, Vec3::Zero());
  const std::size_t nh = model.hinges.size();
  hinge_grad_.assign(4 * nh, Vec3::Zero());
  hinge_out_.assign(4 * nh, Vec3::Zero());
  hinge_coef_.assign(nh, 0.0);
  const std::size_t na = model.angles.size();
  angle_p1_.assign(na, Mat3::Zero());
  angle_p2_.assign(na, Mat3::Zero());
  angle_coef_.assign(na, 0.0);
  angle_out_.assign(3 * na, Vec3::Zero());
  for (auto* v : {&b_, &dv_, &r_, &c_, &q_, &s_, &normal_}) v->assign(n, Vec3::Zero());
  diag_.assign(n, 0.0);
  for (auto* v : {&end_, &landed_normal_, &landed_velocity_}) v->assign(n, Vec3::Zero());
  weight_.assign(n, 0.0);
  landed_.assign(n, 0);
  precond_.assign(n, Mat3::Zero());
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
    num_threads(ctx.in.threads) if (std::size_t(ne) > kParallelGrain)
  for (std::ptrdiff_t e = 0; e < ne; ++e) {
    const Vec3 d = p[std::size_t(m.springs.a[e])] - p[std::size_t(m.springs.b[e])];
    spring_out_[e] = Vec3(hxx_[e] * d.x() + hxy_[e] * d.y() + hxz_[e] * d.z(),
                          hxy_[e] * d.x() + hyy_[e] * d.y() + hyz_[e] * d.z(),
                          hxz_[e] * d.x() + hyz_[e] * d.y() + hzz_[e] * d.z());
  }
  const std::ptrdiff_t nh = std::ptrdiff_t(m.hinges.size());
#pragma omp parallel for schedule(static) \
    num_threads(ctx.in.threads) if (std::size_t(nh) > kParallelGrain)
  for (std::ptrdiff_t h = 0; h < nh; ++h) {
    const Vec3* g = &hinge_grad_[4 * std::size_t(h)];
    const double sum =
        g[0].dot(p[std::size_t(m.hinges.a[h])]) + g[1].dot(p[std::size_t(m.hinges.b[h])]) +
        g[2].dot(p[std::size_t(m.hinges.c[h])]) + g[3].dot(p[std::size_t(m.hinges.d[h])]);
    for (int k = 0; k < 4; ++k)
      hinge_out_[4 * std::size_t(h) + std::size_t(k)] = hinge_coef_[h] * sum * g[k];
  }
  multiply_angles(m, ctx, p);
  gather(ctx, p, out, np);
}

// out_a = c P1 s, out_c = c P2 s, out_b = -(out_a + out_c), with s = J p = P1 (p_a - p_b) +
// P2 (p_c - p_b): the product J^T (c J p) of one angle spring.
void ImplicitEuler::multiply_angles(const Model& m, const StepContext& ctx,
                                    const std::vector<Vec3>& p) {
  const std::ptrdiff_t na = std::ptrdiff_t(m.angles.size());
#pragma omp parallel for schedule(static) \
    num_threads(ctx.in.threads) if (std::size_t(na) > kParallelGrain)
  for (std::ptrdiff_t k = 0; k < na; ++k) {
    const Vec3& pb = p[std::size_t(m.angles.b[k])];
    const Vec3 s = angle_p1_[k] * (p[std::size_t(m.angles.a[k])] - pb) +
                   angle_p2_[k] * (p[std::size_t(m.angles.c[k])] - pb);
    Vec3* out = &angle_out_[3 * std::size_t(k)];
    out[0] = angle_coef_[k] * (angle_p1_[k] * s);
    out[2] = angle_coef_[k] * (angle_p2_[k] * s);
    out[1] = -out[0] - out[2];
  }
}

void ImplicitEuler::gather(const StepContext& ctx, const std::vector<Vec3>& p,
                           std::vector<Vec3>& out, std::ptrdiff_t np) const {
#pragma omp parallel for schedule(static) \
    num_threads(ctx.in.threads) if (std::size_t(np) > kParallelGrain)
  for (std::ptrdiff_t i = 0; i < np; ++i) {
    Vec3 sum = diag_[i] * p[i];
    if (friction_[i] > 0.0) sum += friction_[i] * (p[i] - normal_[i].dot(p[i]) * normal_[i]);
    for (std::int32_t k = ctx.adjacency_offset[i]; k < ctx.adjacency_offset[i + 1]; ++k) {
      const std::int32_t entry = ctx.adjacency[k];
      if (entry & 1)
        sum -= spring_out_[std::size_t(entry >> 1)];
      else
        sum += spring_out_[std::size_t(entry >> 1)];
    }
    for (std::int32_t k = ctx.hinge_forces.offset[i]; k < ctx.hinge_forces.offset[i + 1]; ++k)
      sum += hinge_out_[std::size_t(ctx.hinge_forces.slot[k])];
    for (std::int32_t k = ctx.angle_forces.offset[i]; k < ctx.angle_forces.offset[i + 1]; ++k)
      sum += angle_out_[std::size_t(ctx.angle_forces.slot[k])];
    out[i] = sum;
  }
}

// Blocks H_e = h^2 K_e + h C_e, the right-hand side h (f0 - h sum K_e (v0_a - v0_b)) and each
// particle's diagonal block of A, for the block-Jacobi preconditioner (inverted in advance, once
// friction has added to it). A block is rotation invariant where the scalar diagonal is not: a
// strip or sheet hanging at an angle to the axes couples x, y and z in every spring block, and
// Jacobi on the scalar diagonal then takes about twice the iterations.
void ImplicitEuler::assemble(const Model& m, const State& s, StepContext& ctx) {
  const double h = ctx.in.dt;
  const std::ptrdiff_t ne = std::ptrdiff_t(m.springs.size()), np = std::ptrdiff_t(m.particle_count);
#pragma omp parallel for schedule(static) \
    num_threads(ctx.in.threads) if (std::size_t(ne) > kParallelGrain)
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
  assemble_angles(m, s, ctx);
  const std::ptrdiff_t nh = std::ptrdiff_t(m.hinges.size());
#pragma omp parallel for schedule(static) \
    num_threads(ctx.in.threads) if (std::size_t(nh) > kParallelGrain)
  for (std::ptrdiff_t k = 0; k < nh; ++k) {
    const std::int32_t v[4] = {m.hinges.a[k], m.hinges.b[k], m.hinges.c[k], m.hinges.d[k]};
    Vec3 x[4];
    for (int j = 0; j < 4; ++j) x[j] = Vec3(s.x[v[j]], s.y[v[j]], s.z[v[j]]);
    Vec3* g = &hinge_grad_[4 * std::size_t(k)];
    double theta = 0.0;
    if (!detail::dihedral(x[0], x[1], x[2], x[3], theta, g))
      for (int j = 0; j < 4; ++j) g[j].setZero();
    hinge_coef_[k] = h * h * m.hinges.stiffness[k];
    double rate = 0.0;  // g . v0
    for (int j = 0; j < 4; ++j) rate += g[j].dot(Vec3(s.vx[v[j]], s.vy[v[j]], s.vz[v[j]]));
    for (int j = 0; j < 4; ++j)
      hinge_out_[4 * std::size_t(k) + std::size_t(j)] = -hinge_coef_[k] * rate * g[j];
  }
#pragma omp parallel for schedule(static) \
    num_threads(ctx.in.threads) if (std::size_t(np) > kParallelGrain)
  for (std::ptrdiff_t i = 0; i < np; ++i) {
    diag_[i] = m.mass[i] + h * ctx.in.drag * m.area[i];
    Vec3 rhs = h * Vec3(ctx.fx[i], ctx.fy[i], ctx.fz[i]);
    Mat3 pre = diag_[i] * Mat3::Identity();
    for (std::int32_t k = ctx.adjacency_offset[i]; k < ctx.adjacency_offset[i + 1]; ++k) {
      const std::int32_t entry = ctx.adjacency[k], e = entry >> 1;
      rhs += (entry & 1) ? Vec3(-spring_out_[e]) : spring_out_[e];
      pre(0, 0) += hxx_[e], pre(0, 1) += hxy_[e], pre(0, 2) += hxz_[e];
      pre(1, 1) += hyy_[e], pre(1, 2) += hyz_[e], pre(2, 2) += hzz_[e];
    }
    for (std::int32_t k = ctx.hinge_forces.offset[i]; k < ctx.hinge_forces.offset[i + 1]; ++k) {
      const std::size_t slot = std::size_t(ctx.hinge_forces.slot[k]);
      rhs += hinge_out_[slot];
      pre += hinge_coef_[slot / 4] * hinge_grad_[slot] * hinge_grad_[slot].transpose();
    }
    for (std::int32_t k = ctx.angle_forces.offset[i]; k < ctx.angle_forces.offset[i + 1]; ++k) {
      const std::size_t slot = std::size_t(ctx.angle_forces.slot[k]), e = slot / 3;
      rhs += angle_out_[slot];
      const Mat3 j = slot % 3 == 0   ? angle_p1_[e]
                     : slot % 3 == 2 ? angle_p2_[e]
                                     : Mat3(-(angle_p1_[e] + angle_p2_[e]));
      pre += angle_coef_[e] * (j * j);  // J symmetric: J^T J
    }
    b_[i] = rhs;
    pre(1, 0) = pre(0, 1), pre(2, 0) = pre(0, 2), pre(2, 1) = pre(1, 2);
    precond_[i] = pre;
  }
}

// Per angle spring: P1, P2 at the current positions, h^2 k, and h^2 df/dx v0 = -h^2 k J^T J v0
// into angle_out_ for the right-hand side.
void ImplicitEuler::assemble_angles(const Model& m, const State& s, StepContext& ctx) {
  const double h = ctx.in.dt;
  const std::ptrdiff_t na = std::ptrdiff_t(m.angles.size());
#pragma omp parallel for schedule(static) \
    num_threads(ctx.in.threads) if (std::size_t(na) > kParallelGrain)
  for (std::ptrdiff_t k = 0; k < na; ++k) {
    const std::int32_t a = m.angles.a[k], b = m.angles.b[k], c = m.angles.c[k];
    Vec3 r;
    if (!detail::angle_spring(Vec3(s.x[a], s.y[a], s.z[a]), Vec3(s.x[b], s.y[b], s.z[b]),
                              Vec3(s.x[c], s.y[c], s.z[c]), r, angle_p1_[k], angle_p2_[k])) {
      angle_p1_[k].setZero();
      angle_p2_[k].setZero();
    }
    angle_coef_[k] = h * h * m.angles.stiffness[k];
    const Vec3 vb(s.vx[b], s.vy[b], s.vz[b]);
    const Vec3 jv = angle_p1_[k] * (Vec3(s.vx[a], s.vy[a], s.vz[a]) - vb) +
                    angle_p2_[k] * (Vec3(s.vx[c], s.vy[c], s.vz[c]) - vb);
    Vec3* out = &angle_out_[3 * std::size_t(k)];
    out[0] = -angle_coef_[k] * (angle_p1_[k] * jv);
    out[2] = -angle_coef_[k] * (angle_p2_[k] * jv);
    out[1] = -out[0] - out[2];
  }
}

// Which particles are held, and which touch a collider (within 1 um of its offset surface,
// where the collision stage leaves them) and would move into it: their normal velocity is
// prescribed, to -phi / h (reaching the surface this step) or 0. Particles further out that
// penetrate during the step are projected out by the collision stage, as for the explicit
// solvers. (Speculative constraints on every particle predicted to arrive within the step
// were tried: on a sphere they fed energy into the sheet at impact and blew it up.)
void ImplicitEuler::classify(const Model& m, const State& s, const StepContext& ctx) {
  const double h = ctx.in.dt;
  for (std::size_t i = 0; i < m.particle_count; ++i) {
    type_[i] = s.inv_mass[i] == 0.0 ? kFixed : kFree;
    if (type_[i] == kFixed || !ctx.in.colliders) continue;
    const Vec3 v(s.vx[i], s.vy[i], s.vz[i]), f(ctx.fx[i], ctx.fy[i], ctx.fz[i]);
    for (std::size_t c = 0; c < ctx.in.colliders->size(); ++c) {
      const ColliderSettings& collider = (*ctx.in.colliders)[c].settings();
      const detail::ContactQuery q = ctx.in.colliders->query(c, Vec3(s.x[i], s.y[i], s.z[i]));
      if (q.phi > kTouching) continue;
      const Vec3 n = q.normal;
      // The normal velocity that reaches the surface in one step, relative to the surface's
      // own; a particle already inside is held (relative 0) and projected out by the
      // collision stage, never launched out at -phi / h.
      const double target = (q.phi > 0.0 ? -q.phi / h : 0.0) + n.dot(q.velocity);
      const double predicted = n.dot(v) + h * n.dot(f) / m.mass[i];
      if (predicted >= target) continue;  // stays out (or leaves) on its own
      type_[i] = kContact;
      normal_[i] = n;
      target_[i] = target;
      // Friction (see advance) needs the normal impulse: last step's if the particle was in
      // contact, else what stopping its predicted approach takes.
      impulse_[i] = std::max(impulse_[i], m.mass[i] * (target - predicted));
      contact_friction_[i] = collider.friction;
      contact_static_[i] = collider.static_friction;
      surface_velocity_[i] = q.velocity;
      break;  // one contact constraint per particle; collide_all resolves the rest
    }
  }
}

void ImplicitEuler::advance(const Model& m, State& s, StepContext& ctx) {
  const std::size_t n = m.particle_count;
  if (contact_friction_.size() != n) {
    for (auto* v : {&contact_friction_, &contact_static_, &target_, &impulse_, &friction_})
      v->assign(n, 0.0);
    surface_velocity_.assign(n, Vec3::Zero());
  }
  compute_forces(m, s, ctx);
  assemble(m, s, ctx);
  classify(m, s, ctx);

  add_friction(m, s, ctx);
  // dv starts at the constraint values z: a contact's normal velocity becomes its target.
  for (std::size_t i = 0; i < n; ++i) {
    dv_[i].setZero();
    if (type_[i] == kContact) {
      const Vec3 v(s.vx[i], s.vy[i], s.vz[i]);
      dv_[i] = (target_[i] - normal_[i].dot(v)) * normal_[i];
    }
  }
  solve(m, ctx);

  // The contact impulse along n is what the constraint supplied: (A dv - b) . n, in kg m/s;
  // the next step's friction uses it.
  multiply(m, ctx, dv_, q_);
  const double h = ctx.in.dt;
  for (std::size_t i = 0; i < n; ++i) {
    impulse_[i] = type_[i] == kContact ? std::max(0.0, (q_[i] - b_[i]).dot(normal_[i])) : 0.0;
    const Vec3 v = Vec3(s.vx[i], s.vy[i], s.vz[i]) + dv_[i];
    s.vx[i] = v.x(), s.vy[i] = v.y(), s.vz[i] = v.z();
    end_[i] = Vec3(s.x[i] + h * v.x(), s.y[i] + h * v.y(), s.z[i] + h * v.z());
  }
  limit_strain(m, s, ctx);
  for (std::size_t i = 0; i < n; ++i)
    s.x[i] = end_[i].x(), s.y[i] = end_[i].y(), s.z[i] = end_[i].z();
}

// Strain limiting after the solve (Provot 1995, "Deformation constraints in a mass-spring
// model to describe rigid cloth behavior", section 5): a structural spring longer than
// (1 + limit) times its rest length at the end of the step has its ends moved towards each
// other, in proportion to their inverse masses (pins stay), in Gauss-Seidel sweeps; each move
// changes the velocity by the same amount over h, so that x1 = x0 + h v1 still holds (Bridson,
// Fedkiw & Anderson 2002, section 7, apply it as impulses). Contact is part of the sweeps:
// a particle whose step ends inside a collider first stops where its path meets the surface,
// and one that a sweep pulls inside goes back out along the normal, so that the collision stage
// finds nothing left to push (and no spring is stretched by its push). This catches what one
// linearisation per step misses at large steps: a flat sheet has no stiffness across its plane,
// so the particles beside the pins fall freely in the first step, and the particles that land
// within a step stop while their neighbours still move.
void ImplicitEuler::limit_strain(const Model& m, State& s, const StepContext& ctx) {
  for (std::size_t i = 0; i < m.particle_count; ++i) {
    weight_[i] = s.inv_mass[i];
    landed_[i] = 0;
  }
  project_out(m, s, ctx, true);
  for (int pass = 0; pass < kLimitPasses; ++pass) {
    const double worst = limit_pass(m, s, ctx);
    project_out(m, s, ctx, false);
    if (worst <= kLimitTolerance) break;
  }
  // A landed particle keeps no velocity into the surface (an inelastic contact, Bridson et al.
  // 2002, section 7.1); the next step's solve holds it there (classify).
  for (std::size_t i = 0; i < m.particle_count; ++i) {
    if (!landed_[i]) continue;
    const Vec3 v(s.vx[i], s.vy[i], s.vz[i]);
    const double vn = landed_normal_[i].dot(v - landed_velocity_[i]);
    if (vn >= 0.0) continue;
    s.vx[i] -= vn * landed_normal_[i].x();
    s.vy[i] -= vn * landed_normal_[i].y();
    s.vz[i] -= vn * landed_normal_[i].z();
  }
}

// Free particles whose end position is inside a collider go to kOutside beyond its offset
// surface: on the first call (`path`), those that started clear of it where their step's path
// first meets the surface (by bisection), as the collision stage's swept test would stop them;
// the others (already touching, or pulled in by a sweep) along the normal, so that they slide.
// The velocity changes by the move over h on the path, not along the normal (that would
// launch them).
void ImplicitEuler::project_out(const Model& m, State& s, const StepContext& ctx, bool path) {
  if (!ctx.in.colliders) return;
  constexpr double kOutside = 1e-7;  // m: beyond the surface, within classify's touching band
  const double h = ctx.in.dt;
  for (std::size_t i = 0; i < m.particle_count; ++i) {
    if (weight_[i] == 0.0) continue;
    for (std::size_t c = 0; c < ctx.in.colliders->size(); ++c) {
      const Vec3 x1 = end_[i];
      if (ctx.in.colliders->point_clear(c, x1.x(), x1.y(), x1.z())) continue;
      detail::ContactQuery q = ctx.in.colliders->query(c, x1);
      if (q.phi >= 0.0) continue;
      Vec3 out(s.x[i], s.y[i], s.z[i]), in = x1;
      if (path && ctx.in.colliders->query(c, out).phi > kTouching) {
        constexpr int kBisections = 32;  // of a path of at most a few cm: well below 1 nm
        for (int k = 0; k < kBisections; ++k) {
          const Vec3 mid = 0.5 * (out + in);
          (ctx.in.colliders->query(c, mid).phi < 0.0 ? in : out) = mid;
        }
        q = ctx.in.colliders->query(c, out);
        out += (kOutside - q.phi) * q.normal;
        const Vec3 move = out - x1;
        s.vx[i] += move.x() / h, s.vy[i] += move.y() / h, s.vz[i] += move.z() / h;
      } else {
        out = x1 + (kOutside - q.phi) * q.normal;
      }
      end_[i] = out;
      landed_[i] = 1;
      landed_normal_[i] = q.normal;
      landed_velocity_[i] = q.velocity;
      break;
    }
  }
}

// One Gauss-Seidel sweep over the structural springs; the largest relative excess found over
// the length allowed (before its correction).
double ImplicitEuler::limit_pass(const Model& m, State& s, const StepContext& ctx) {
  const Springs& sp = m.springs;
  const double h = ctx.in.dt;
  double worst = 0.0;
  for (std::size_t e = 0; e < sp.size(); ++e) {
    if (sp.kind[e] != SpringKind::kStructural || s.broken[e]) continue;
    const std::int32_t a = sp.a[e], b = sp.b[e];
    const double wa = weight_[a], wb = weight_[b];
    if (wa + wb == 0.0) continue;
    const Vec3 d = end_[a] - end_[b];
    const double length = d.norm();
    const double longest =
        std::max((1.0 + kStrainLimit) * sp.rest[e], (1.0 + kStrainRate * h) * ctx.spring_length[e]);
    if (length <= longest) continue;
    worst = std::max(worst, length / longest - 1.0);
    const Vec3 move = (length - longest) / (length * (wa + wb)) * d;  // Provot eq. 11
    end_[a] -= wa * move;
    end_[b] += wb * move;
    s.vx[a] -= wa * move.x() / h, s.vy[a] -= wa * move.y() / h, s.vz[a] -= wa * move.z() / h;
    s.vx[b] += wb * move.x() / h, s.vy[b] += wb * move.y() / h, s.vz[b] += wb * move.z() / h;
  }
  return worst;
}

// Filtered PCG (Baraff & Witkin 1998, fig. 2) on A dv = b from dv_'s values, with the blocks
// in precond_ (inverted here).
void ImplicitEuler::solve(const Model& m, StepContext& ctx) {
  const std::size_t n = m.particle_count;
  for (std::size_t i = 0; i < n; ++i)
    precond_[i] = precond_[i].inverse().eval();  // 3x3 by cofactors; SPD, so invertible
  use_factor_ = false;
  if (cholesky_) {
    if (refactor_ || ctx.in.dt != factor_dt_) build_factor(m);
    factor_dt_ = ctx.in.dt;
    use_factor_ = factor_.ready();
  }
  // delta0 = filter(b)^T P^-1 filter(b), with r_ = filter(b) here.
  r_ = b_;
  filter(r_);
  precondition(r_, s_);
  const double delta0 = dot(r_, s_, partial_, ctx.in.threads);
  multiply(m, ctx, dv_, q_);
  for (std::size_t i = 0; i < n; ++i) r_[i] = b_[i] - q_[i];
  filter(r_);
  precondition(r_, c_);
  filter(c_);
  double delta = dot(r_, c_, partial_, ctx.in.threads);
  // The residual is relative to the right-hand side or, when that is smaller, to the weight's
  // impulse over the step (as delta, in J: M (h g)^2): near rest b is the rounding of a force
  // balance, and asking for 1e-7 of that kept a settled 40-segment strip at the 500 cap every
  // step. Below kFloor (J) the system is solved to rounding anyway: iterating on rounding
  // noise can lose conjugacy and diverge.
  const double weight = m.total_mass * (ctx.in.dt * ctx.in.gravity).squaredNorm();
  const double target = cg_tolerance_ * cg_tolerance_ * std::max(delta0, weight);
  int it = 0;
  constexpr double kFloor = 1e-32;
  while (it < cg_max_iterations_ && delta > target && delta > kFloor) {
    multiply(m, ctx, c_, q_);
    filter(q_);
    const double cq = dot(c_, q_, partial_, ctx.in.threads);
    if (!(cq > 0.0)) break;
    const double alpha = delta / cq;
    for (std::size_t i = 0; i < n; ++i) {
      dv_[i] += alpha * c_[i];
      r_[i] -= alpha * q_[i];
    }
    precondition(r_, s_);
    const double previous = delta;
    delta = dot(r_, s_, partial_, ctx.in.threads);
    const double beta = delta / previous;
    for (std::size_t i = 0; i < n; ++i) c_[i] = s_[i] + beta * c_[i];
    filter(c_);
    ++it;
  }
  ctx.report.solver_iterations += it;
  refactor_ = it > kRefactorAfter;
  if (it >= cg_max_iterations_ && delta > target && delta > kFloor)
    ctx.report.solver_converged = false;
  const double scale = std::max(delta0, weight);
  ctx.report.solver_residual = scale > 0.0 ? std::sqrt(std::max(0.0, delta) / scale) : 0.0;
}

// z = P^-1 r: the factor's solve, or the inverted 3x3 diagonal blocks.
void ImplicitEuler::precondition(const std::vector<Vec3>& r, std::vector<Vec3>& z) const {
  if (use_factor_) {
    factor_.solve(r, z);
    return;
  }
  for (std::size_t i = 0; i < r.size(); ++i) z[i] = precond_[i] * r[i];
}

// Coulomb friction inside the solve, so that the cloth around a contact sees it. The friction
// force -mu J/h t (t the sliding direction, J the normal impulse) is linearised as a tangential
// damping c: backward Euler adds h c to the contact's block in the tangent plane and -h c v_t to
// b, so the solve's friction impulse is h c v_t', v_t' the sliding velocity (relative to the
// collider's surface) at the end of the step. h c = mu J / |v_t'| makes it exactly mu J, with
// v_t' predicted from the step's forces: v_t + h f_t / m less the friction's own mu J / m.
// (Linearising about the start's v_t gave mu J |v_t'| / |v_t|: 4 % too much friction on the
// incline at one step a frame, where the patch gains 2 % of its speed each step.) A particle
// whose predicted slip is below kSlowest gets the capped c and sticks (static friction).
// (Applying friction after the solve instead, as the explicit solvers do, stalls contact
// particles that the solve assumed free and stretched the cloth around them by 30 % and more.)
void ImplicitEuler::add_friction(const Model& m, const State& s, const StepContext& ctx) {
  constexpr double kSlowest = 1e-4;   // m/s: below this a particle counts as sticking
  constexpr double kSticking = 1e-3;  // m/s: slower than this, static friction applies
  for (std::size_t i = 0; i < m.particle_count; ++i) {
    friction_[i] = 0.0;
    if (type_[i] != kContact || contact_friction_[i] <= 0.0 || impulse_[i] <= 0.0) continue;
    const Vec3& n = normal_[i];
    const Vec3 v = Vec3(s.vx[i], s.vy[i], s.vz[i]) - surface_velocity_[i];  // relative
    const Vec3 vt = v - n.dot(v) * n;
    const Vec3 f(ctx.fx[i], ctx.fy[i], ctx.fz[i]);
    const Vec3 free = vt + ctx.in.dt / m.mass[i] * (f - n.dot(f) * n);  // m/s, without friction
    const double mu = vt.norm() < kSticking ? contact_static_[i] : contact_friction_[i];
    const double slip = free.norm() - mu * impulse_[i] / m.mass[i];  // m/s, |v_t'|
    const double hc = std::min(mu * impulse_[i] / std::max(slip, kSlowest),
                               1e3 * m.mass[i]);  // kg, capped so CG stays well conditioned
    friction_[i] = hc;
    b_[i] -= hc * vt;
    precond_[i] += hc * (Mat3::Identity() - n * n.transpose());
  }
}

// The contact state a step leaves for the next: the normal impulse (the friction bound of the
// next step) and what the contact was, per particle.
void ImplicitEuler::save(detail::BinaryWriter& out) const {
  for (const auto* v : {&contact_friction_, &contact_static_, &target_, &impulse_, &friction_})
    out.put(*v);
  out.put(surface_velocity_);
}

void ImplicitEuler::load(detail::BinaryReader& in) {
  for (auto* v : {&contact_friction_, &contact_static_, &target_, &impulse_, &friction_})
    in.get(*v);
  in.get(surface_velocity_);
}

}  // namespace drape
