// Backward Euler, m (v - v0) = h f(x0 + h v, v), solved for v by local-global iterations on a
// matrix that is factored once (Liu, Bargteil, O'Brien & Kavan 2013, "Fast simulation of
// mass-spring systems"; Bouaziz et al. 2014, "Projective Dynamics"). Each iteration evaluates
// the exact forces at the iterate (the local step: every spring, hinge and angle spring at its
// present shape) and corrects v by A^-1 r, r = h f - m (v - v0), with the constant matrix
//   A = M + h D + sum over springs (h^2 k + h c) L_e + sum over bending elements h^2 k Q_e,
// L_e the spring's graph Laplacian and Q_e a bending element's at rest. For springs this is
// exactly Liu et al.'s global step; in general it is a quasi-Newton iteration whose fixed
// Hessian bounds the true one (Liu, Bouaziz & Kavan 2017, "Quasi-Newton methods for real-time
// simulation of hyperelastic materials", sec. 3), so it converges without a line search.
// A is the same for x, y and z and changes only when the held particles, the springs (a tear)
// or the step change; its factor (projective_factor.h) makes each iteration carry a correction
// across the whole sheet, where a Gauss-Seidel sweep carries it one edge.
//
// Contacts: after each correction, a particle that ends inside a collider is put back on its
// surface; from then on the part of its residual that pushes it in is dropped (the collider
// supplies it), and that part is the normal impulse of Coulomb friction (add_contact), which
// enters the residual, so the springs feel it within the step.
#include "solvers/projective.h"

#include "collision/collider.h"
#include "model/dihedral.h"

#include <drape/error.h>

#include <algorithm>
#include <cmath>

namespace drape {

namespace {

// Adds k c c^T, with sum_i c_i = 0, as couplings: k c c^T = sum_{i<j} (-k c_i c_j) L_ij.
template <int N>
void add_rank_one(detail::LaplacianSystem& sys, const std::int32_t (&v)[N], const double (&c)[N],
                  double k) {
  for (int i = 0; i < N; ++i)
    for (int j = i + 1; j < N; ++j) {
      sys.a.push_back(v[i]);
      sys.b.push_back(v[j]);
      sys.weight.push_back(-k * c[i] * c[j]);
    }
}

}  // namespace

void Projective::prepare(const Model& model, const Kinematics&, StepContext&) {
  const std::size_t n = model.particle_count;
  for (auto* v : {&x0_, &v0_, &v_, &dv_, &v_best_, &v_prev_, &work_}) v->assign(3 * n, 0.0);
  total_mass_ = 0.0;
  for (const double mass : model.mass) total_mass_ += mass;
  contact_.assign(n, -1);
  contact_normal_.assign(n, Vec3::Zero());
  contact_velocity_.assign(n, Vec3::Zero());
  impulse_.assign(n, 0.0);
  factored_ = false;  // the topology or the held set changed: factor again at the next step
}

// Bending at rest as couplings: a hinge's Gram matrix of its rest gradients (g_i . g_j), which
// bounds its Gauss-Newton Hessian k g g^T for a flat hinge, and an angle spring's second
// difference d = (1/l1, -1/l1 - 1/l2, 1/l2), which is its Hessian straight, up to the
// projector on the plane normal to the segment.
void Projective::add_bending(const Model& m, double h) {
  const auto rest = [&m](std::int32_t i) {
    return Vec3(m.rest_x[std::size_t(i)], m.rest_y[std::size_t(i)], m.rest_z[std::size_t(i)]);
  };
  for (std::size_t k = 0; k < m.hinges.size(); ++k) {
    const std::int32_t v[4] = {m.hinges.a[k], m.hinges.b[k], m.hinges.c[k], m.hinges.d[k]};
    Vec3 g[4];
    double theta = 0.0;
    if (!detail::dihedral(rest(v[0]), rest(v[1]), rest(v[2]), rest(v[3]), theta, g)) continue;
    const double w = h * h * m.hinges.stiffness[k];
    for (int i = 0; i < 4; ++i)
      for (int j = i + 1; j < 4; ++j) {
        system_.a.push_back(v[i]);
        system_.b.push_back(v[j]);
        system_.weight.push_back(-w * g[i].dot(g[j]));
      }
  }
  for (std::size_t k = 0; k < m.angles.size(); ++k) {
    const std::int32_t v[3] = {m.angles.a[k], m.angles.b[k], m.angles.c[k]};
    const double l1 = (rest(v[1]) - rest(v[0])).norm(), l2 = (rest(v[2]) - rest(v[1])).norm();
    if (!(l1 > 1e-12) || !(l2 > 1e-12)) continue;
    const double c[3] = {1.0 / l1, -1.0 / l1 - 1.0 / l2, 1.0 / l2};
    add_rank_one(system_, v, c, h * h * m.angles.stiffness[k]);
  }
}

void Projective::refactor_if_needed(const Model& m, const State& s, const StepContext& ctx) {
  const double h = ctx.in.dt;
  const std::size_t n = m.particle_count;
  bool same = factored_ && factored_dt_ == h && factored_broken_ == s.broken_count;
  for (std::size_t i = 0; same && i < n; ++i) same = factored_fixed_[i] == (s.inv_mass[i] == 0.0);
  if (same) return;
  system_ = {};
  system_.diagonal.resize(n);
  system_.fixed.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    system_.diagonal[i] = m.mass[i] + h * ctx.in.drag * m.area[i];
    system_.fixed[i] = s.inv_mass[i] == 0.0;
  }
  for (std::size_t e = 0; e < m.springs.size(); ++e) {
    const double k = s.stiffness[e];
    system_.a.push_back(m.springs.a[e]);
    system_.b.push_back(m.springs.b[e]);
    system_.weight.push_back(h * h * k + h * s.damping[e]);  // k is finite: the loader says so
  }
  add_bending(m, h);
  if (!factor_.factor(system_))
    throw Error(ErrorKind::kInput,
                "the projective solver's matrix is not positive definite (a bending stiffness "
                "below zero?)");
  factored_ = true;
  factored_dt_ = h;
  factored_broken_ = s.broken_count;
  factored_fixed_ = system_.fixed;
  diagonal_ = system_.diagonal;  // the mass part; add the couplings' share
  for (std::size_t e = 0; e < system_.a.size(); ++e)
    for (const std::int32_t p : {system_.a[e], system_.b[e]})
      diagonal_[std::size_t(p)] += system_.weight[e];
}

// v0 and x0, and the first iterate: the velocity gravity and drag alone give (held particles
// keep their scripted velocity).
void Projective::predict(const Model& m, const State& s, const StepContext& ctx) {
  const double h = ctx.in.dt;
  const std::ptrdiff_t n = std::ptrdiff_t(m.particle_count);
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    const double v[3] = {s.vx[i], s.vy[i], s.vz[i]}, x[3] = {s.x[i], s.y[i], s.z[i]};
    const double keep =
        s.inv_mass[i] > 0.0 ? m.mass[i] / (m.mass[i] + h * ctx.in.drag * m.area[i]) : 1.0;
    for (int c = 0; c < 3; ++c) {
      const std::size_t k = 3 * std::size_t(i) + std::size_t(c);
      x0_[k] = x[c];
      v0_[k] = v[c];
      v_[k] = s.inv_mass[i] > 0.0 ? keep * (v[c] + h * ctx.in.gravity[c]) : v[c];
    }
    contact_[std::size_t(i)] = -1;
    impulse_[std::size_t(i)] = 0.0;
  }
}

// Places the state at the iterate: x = x0 + h v.
void Projective::place(const Model& m, State& s, double h) {
  const std::ptrdiff_t n = std::ptrdiff_t(m.particle_count);
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    const double* v = &v_[3 * std::size_t(i)];
    const double* x = &x0_[3 * std::size_t(i)];
    s.vx[i] = v[0], s.vy[i] = v[1], s.vz[i] = v[2];
    s.x[i] = x[0] + h * v[0], s.y[i] = x[1] + h * v[1], s.z[i] = x[2] + h * v[2];
  }
}

// The forces at the iterate (the local step) and the residual r = h f - m (v - v0) into dv_,
// zero on held particles, without the part that pushes a contact into its collider (whose
// size is kept as the contact's impulse). Returns sum |r|^2 / m, twice the kinetic energy
// the residual momentum would carry.
double Projective::residual(const Model& m, State& s, StepContext& ctx) {
  place(m, s, ctx.in.dt);
  compute_forces(m, s, ctx);
  const double h = ctx.in.dt;
  const std::ptrdiff_t n = std::ptrdiff_t(m.particle_count);
  double norm = 0.0;
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    double* r = &dv_[3 * std::size_t(i)];
    if (s.inv_mass[i] == 0.0) {
      r[0] = r[1] = r[2] = 0.0;
      continue;
    }
    const double f[3] = {ctx.fx[i], ctx.fy[i], ctx.fz[i]};
    for (int c = 0; c < 3; ++c) {
      const std::size_t k = 3 * std::size_t(i) + std::size_t(c);
      r[c] = h * f[c] - m.mass[i] * (v_[k] - v0_[k]);
    }
    if (contact_[std::size_t(i)] >= 0) add_contact(ctx, i, r);
    norm += (r[0] * r[0] + r[1] * r[1] + r[2] * r[2]) / m.mass[i];
  }
  return norm;
}

// Puts free particles that the iterate takes inside a collider back on its surface.
void Projective::contacts(const Model& m, const StepContext& ctx) {
  if (!ctx.in.colliders || ctx.in.colliders->empty()) return;
  const detail::ColliderSet& colliders = *ctx.in.colliders;
  const double h = ctx.in.dt;
  for (std::size_t i = 0; i < m.particle_count; ++i) {
    if (factored_fixed_[i]) continue;
    double* v = &v_[3 * i];
    const double* x0 = &x0_[3 * i];
    Vec3 q(x0[0] + h * v[0], x0[1] + h * v[1], x0[2] + h * v[2]);
    for (std::size_t c = 0; c < colliders.size(); ++c) {
      if (colliders.point_clear(c, q.x(), q.y(), q.z())) continue;
      const detail::ContactQuery cq = colliders.query(c, q);
      if (cq.phi >= 0.0) continue;
      q -= cq.phi * cq.normal;
      contact_[i] = std::int32_t(c);
      contact_normal_[i] = cq.normal;
      contact_velocity_[i] = cq.velocity;
      for (int k = 0; k < 3; ++k) v[k] = (q[k] - x0[k]) / h;
    }
  }
}

// A contact's part of the residual: the collider takes the part that pushes the particle in
// (its size J is the normal impulse) and adds Coulomb friction -mu J t against the slip t
// relative to its surface, regularised below a slip speed (smooth at rest, as in Li et al.
// 2020, "Incremental potential contact", sec. 5): kStick, or more where the friction's
// stiffness mu J / speed would pass half the particle's diagonal of A, which A does not hold
// (the iteration would then diverge).
void Projective::add_contact(const StepContext& ctx, std::ptrdiff_t i, double* r) {
  constexpr double kStick = 1e-3;  // m/s: slower slip is treated as sticking
  const std::size_t p = std::size_t(i);
  const Vec3& nn = contact_normal_[p];
  const double push = r[0] * nn.x() + r[1] * nn.y() + r[2] * nn.z();
  const double impulse = std::max(0.0, -push);
  impulse_[p] = impulse;
  if (push < 0.0)
    for (int c = 0; c < 3; ++c) r[c] -= push * nn[c];
  const ColliderSettings& cs = (*ctx.in.colliders)[std::size_t(contact_[p])].settings();
  const double* v = &v_[3 * p];
  Vec3 slip = Vec3(v[0], v[1], v[2]) - contact_velocity_[p];
  slip -= slip.dot(nn) * nn;
  const double speed = slip.norm();
  const double mu = speed < kStick ? cs.static_friction : cs.friction;
  const double scale = mu * impulse / std::max({speed, kStick, 2.0 * mu * impulse / diagonal_[p]});
  for (int c = 0; c < 3; ++c) r[c] -= scale * slip[c];
}

void Projective::advance(const Model& m, State& s, StepContext& ctx) {
  refactor_if_needed(m, s, ctx);
  predict(m, s, ctx);
  contacts(m, ctx);
  // Stop when the residual momentum is below kTolerance of the weight's impulse over the step;
  // keep the best iterate, should an iteration ever grow the residual (it should not).
  constexpr double kTolerance = 1e-4;
  // Chebyshev from the third iterate with rho, the plain iteration's spectral radius as
  // measured on the peer scene (about 0.957 per iteration at 64^2; 0.98 overshoots).
  constexpr int kPlain = 2;
  constexpr double rho = 0.95;
  const double target = kTolerance * kTolerance * total_mass_ * (ctx.in.dt * ctx.in.dt) *
                        ctx.in.gravity.squaredNorm();
  double first = 0.0, best = 0.0, omega = 1.0;
  int it = 0;
  for (; it < iterations_; ++it) {
    const double norm = residual(m, s, ctx);
    if (it == 0) first = norm;
    if (it == 0 || norm < best) {
      best = norm;
      v_best_ = v_;
    }
    if (norm <= target || norm > 4.0 * best) break;
    factor_.solve(dv_.data(), work_.data());
    // Chebyshev semi-iteration (Wang 2015, "A Chebyshev semi-iterative approach for
    // accelerating projective and position-based dynamics", eq. 12), from the third iterate.
    omega = it < kPlain    ? 1.0
            : it == kPlain ? 2.0 / (2.0 - rho * rho)
                           : 4.0 / (4.0 - rho * rho * omega);
    for (std::size_t k = 0; k < v_.size(); ++k) {
      const double next = omega * (v_[k] + dv_[k] - v_prev_[k]) + v_prev_[k];
      v_prev_[k] = v_[k];
      v_[k] = next;
    }
    contacts(m, ctx);
  }
  if (it == iterations_ && residual(m, s, ctx) > best) v_ = v_best_;
  place(m, s, ctx.in.dt);
  ctx.report.solver_iterations += it;
  ctx.report.solver_residual = first > 0.0 ? std::sqrt(best / first) : 0.0;
  ctx.have_forces = false;  // the forces are the last iterate's, not the end's
}

// v_prev_ is the one array a step leaves for the next: the first two (plain) updates compute
// (v + dv - v_prev) + v_prev, which rounds differently for another v_prev, so a resumed run
// needs the one the killed run had.
void Projective::save(detail::BinaryWriter& out) const {
  out.put(v_prev_);
}

void Projective::load(detail::BinaryReader& in) {
  in.get(v_prev_, v_prev_.size(), "the projective solver's last iterate");
}

}  // namespace drape
