// Extended position-based dynamics (Macklin, Mueller & Chentanez 2016, "XPBD: position-based
// simulation of compliant constrained dynamics"), with small steps and one iteration each by
// default (Macklin et al. 2019, "Small steps in physics simulation").
//
// Every spring is a distance constraint C = |x_a - x_b| - l with compliance alpha = 1/k (m/N),
// taken from the same material mapping as the force-based solvers, so the same scene means the
// same cloth (the report's skip-one bending springs too). The dihedral bending elements are
// constraints of their own: a hinge's C = theta - theta0 and an angle spring's three components
// of r, each with compliance 1/k. Tethers (optional) tie particles to the kinematic ones. Each
// step:
//   predict  v += h g (drag implicit), x_prev = x, x += h v
//   solve    `iterations` sweeps (lambda reset each step, eq. 18), each: contact constraints
//            with position-level Coulomb friction (Macklin et al. 2014), then the springs,
//            hinges and angle springs colour by colour, then the tethers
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

#include <omp.h>

#include <algorithm>
#include <cmath>

namespace drape {

namespace {

// Greedy colouring in item order; a particle's used colours are a 64-bit mask. Items that find
// no free colour below 64 go to a last colour, solved serially. `vertices(k, out)` writes the
// particles of item k and returns how many.
template <class Vertices>
detail::Colouring colour_greedy(std::size_t particles, std::size_t items, Vertices vertices) {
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
  detail::Colouring out;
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

// Within the step's parallel region (or serially outside one): each colour's items shared out
// among the threads, the overflow colour on one thread, a barrier after each colour. `kernel(k)`
// takes a position in the colour order.
template <class Kernel>
void for_each_colour(const detail::Colouring& groups, Kernel kernel) {
  const std::size_t colours = groups.offset.size() - 1;
  for (std::size_t c = 0; c < colours; ++c) {
    const std::ptrdiff_t begin = groups.offset[c], end = groups.offset[c + 1];
    if (int(c) == groups.serial) {
#pragma omp single
      for (std::ptrdiff_t k = begin; k < end; ++k) kernel(k);
    } else {
#pragma omp for schedule(static)
      for (std::ptrdiff_t k = begin; k < end; ++k) kernel(k);
    }
  }
}

// Within the step's parallel region (or serially outside one): each colour's whole batches
// shared out among the threads in contiguous ranges, the overflow colour slot by slot on one
// thread, a barrier after each colour. `kernel(begin, end)` takes a range of slots.
template <class Real, class Kernel>
void for_each_batch(const detail::DistanceTable<Real>& t, Kernel kernel) {
  const std::ptrdiff_t threads = omp_get_num_threads(), me = omp_get_thread_num();
  for (std::size_t c = 0; c < t.colours(); ++c) {
    const std::ptrdiff_t begin = t.offset[c], end = t.offset[c + 1];
    if (int(c) == t.serial) {
#pragma omp single
      for (std::ptrdiff_t k = begin; k < end; ++k) kernel(k, k + 1);
      continue;  // the single's barrier
    }
    const std::ptrdiff_t batches = (end - begin) / detail::kLanes;
    const std::ptrdiff_t lo = begin + detail::kLanes * (batches * me / threads);
    const std::ptrdiff_t hi = begin + detail::kLanes * (batches * (me + 1) / threads);
    if (lo < hi) kernel(lo, hi);
#pragma omp barrier
  }
}

// The springs in colour order, each colour sorted by its first particle (a sweep then walks the
// particles in order) and padded with inactive slots on the dummy particle to whole batches.
template <class Real>
detail::DistanceTable<Real> distance_table(const Model& model) {
  const std::size_t n = model.particle_count, e = model.springs.size();
  detail::Colouring colours = colour_greedy(n, e, [&](std::size_t k, std::int32_t* v) {
    v[0] = model.springs.a[k], v[1] = model.springs.b[k];
    return 2;
  });
  const auto first = [&](std::int32_t k) {
    return std::min(model.springs.a[std::size_t(k)], model.springs.b[std::size_t(k)]);
  };
  detail::DistanceTable<Real> t;
  t.serial = colours.serial;
  t.offset.push_back(0);
  for (std::size_t c = 0; c + 1 < colours.offset.size(); ++c) {
    const auto begin = colours.order.begin() + colours.offset[c],
               end = colours.order.begin() + colours.offset[c + 1];
    // The overflow colour keeps its Gauss-Seidel order.
    if (int(c) != colours.serial)
      std::stable_sort(begin, end,
                       [&](std::int32_t i, std::int32_t j) { return first(i) < first(j); });
    for (auto it = begin; it != end; ++it) {
      const auto sp = std::size_t(*it);
      t.spring.push_back(std::int32_t(sp));
      t.a.push_back(model.springs.a[sp]), t.b.push_back(model.springs.b[sp]);
      t.rest.push_back(Real(model.springs.rest[sp]));
    }
    while (t.spring.size() % std::size_t(detail::kLanes) != 0) {
      t.spring.push_back(-1);
      t.a.push_back(std::int32_t(n)), t.b.push_back(std::int32_t(n));
      t.rest.push_back(Real(0));
    }
    t.offset.push_back(std::int32_t(t.spring.size()));
  }
  t.alpha.assign(t.spring.size(), Real(-1));
  t.damping.assign(t.spring.size(), Real(0));
  t.lambda.assign(t.spring.size(), Real(0));
  return t;
}

}  // namespace

template <class Real>
void Xpbd<Real>::prepare(const Model& model, const Kinematics& kinematics, StepContext& ctx) {
  const std::size_t n = model.particle_count, e = model.springs.size(), nh = model.hinges.size();
  springs_ = distance_table<Real>(model);
  spring_slot_.assign(e, 0);
  for (std::size_t k = 0; k < springs_.spring.size(); ++k)
    if (springs_.spring[k] >= 0) spring_slot_[std::size_t(springs_.spring[k])] = std::int32_t(k);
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
  hinge_lambda_.assign(nh, 0.0);
  hinge_alpha_.assign(nh, 0.0);
  compliance_dt_ = -1.0;
  for (auto* v : {&px_, &py_, &pz_}) v->assign(n, 0.0);
  fp_.resize(n);
  build_tethers(model, kinematics, ctx);
}

// The distance constraints, colour by colour, in SIMD batches (xpbd_kernel.cpp).
template <class Real>
void Xpbd<Real>::solve_springs() {
  for_each_batch(springs_, [&](std::ptrdiff_t begin, std::ptrdiff_t end) {
    detail::solve_distances(springs_, fp_, begin, end);
  });
}

// Tethers are one-sided: a particle beyond its tether's length is put back on the sphere of
// that radius about the anchor, which does not move (inverse mass 0). Each tether moves one
// particle, so they run in parallel. They hold while the pins do and until the first tear (a
// cut changes the distances along the cloth).
template <class Real>
void Xpbd<Real>::solve_tethers(const State& s) {
  if (tether_anchor_.empty() || s.broken_count > 0) return;
  const std::ptrdiff_t groups = std::ptrdiff_t(tether_begin_.size()) - 1;
#pragma omp for schedule(static)
  for (std::ptrdiff_t g = 0; g < groups; ++g) {  // one particle's tethers, in order
    Real* __restrict pi = fp_.at(std::size_t(tether_particle_[std::size_t(g)]));
    if (pi[3] == Real(0)) continue;  // the particle is held itself
    for (std::int32_t k = tether_begin_[std::size_t(g)]; k < tether_begin_[std::size_t(g) + 1];
         ++k) {
      const Real* __restrict pa = fp_.at(std::size_t(tether_anchor_[std::size_t(k)]));
      if (pa[3] != Real(0)) continue;  // the pin let go
      const Real dx = pi[0] - pa[0], dy = pi[1] - pa[1], dz = pi[2] - pa[2];
      const Real len2 = dx * dx + dy * dy + dz * dz, l = tether_length_[std::size_t(k)];
      if (len2 <= l * l) continue;
      const Real scale = l / std::sqrt(len2);
      pi[0] = pa[0] + scale * dx, pi[1] = pa[1] + scale * dy, pi[2] = pa[2] + scale * dz;
    }
  }
}

// The bending constraint C = theta - theta0 of a hinge, with compliance 1/k (Macklin et al.
// 2016, eq. 18 with the gradient of model/dihedral.h).
template <class Real>
void Xpbd<Real>::solve_hinge(const Model& m, std::int32_t h) {
  const double alpha = hinge_alpha_[h];
  if (alpha < 0.0) return;
  const std::int32_t v[4] = {m.hinges.a[h], m.hinges.b[h], m.hinges.c[h], m.hinges.d[h]};
  Vec3 x[4], g[4];
  for (int k = 0; k < 4; ++k) x[k] = packed(v[k]);
  double theta = 0.0;
  if (!detail::dihedral(x[0], x[1], x[2], x[3], theta, g)) return;
  double w = 0.0;
  for (int k = 0; k < 4; ++k) w += inverse_mass(v[k]) * g[k].squaredNorm();
  if (w == 0.0) return;
  const double dl = (-(theta - m.hinges.rest_angle[h]) - alpha * hinge_lambda_[h]) / (w + alpha);
  hinge_lambda_[h] += dl;
  for (int k = 0; k < 4; ++k) add(v[k], inverse_mass(v[k]) * dl, g[k]);
}

// An angle spring as three scalar constraints, the components of r = t2 - t1, each with
// compliance 1/k and its own multiplier, solved one after the other (Gauss-Seidel).
template <class Real>
void Xpbd<Real>::solve_angle(const Model& m, std::int32_t k, double h) {
  const double stiffness = m.angles.stiffness[k];
  if (!(stiffness > 0.0)) return;
  const double alpha = 1.0 / (stiffness * h * h);
  const std::int32_t v[3] = {m.angles.a[k], m.angles.b[k], m.angles.c[k]};
  const double w[3] = {inverse_mass(v[0]), inverse_mass(v[1]), inverse_mass(v[2])};
  if (w[0] + w[1] + w[2] == 0.0) return;
  for (int axis = 0; axis < 3; ++axis) {
    Vec3 r;
    Eigen::Matrix3d p1, p2;
    if (!detail::angle_spring(packed(v[0]), packed(v[1]), packed(v[2]), r, p1, p2)) return;
    const Vec3 g[3] = {p1.row(axis).transpose(), -(p1 + p2).row(axis).transpose(),
                       p2.row(axis).transpose()};
    const double wsum =
        w[0] * g[0].squaredNorm() + w[1] * g[1].squaredNorm() + w[2] * g[2].squaredNorm();
    double& lambda = angle_lambda_[3 * std::size_t(k) + std::size_t(axis)];
    const double dl = (-r[axis] - alpha * lambda) / (wsum + alpha);
    lambda += dl;
    for (int j = 0; j < 3; ++j) add(v[j], w[j] * dl, g[j]);
  }
}

// Each spring's damping on its two ends, colour by colour (xpbd_kernel.cpp).
template <class Real>
void Xpbd<Real>::damp_springs(double h) {
  for_each_batch(springs_, [&](std::ptrdiff_t begin, std::ptrdiff_t end) {
    detail::damp_distances(springs_, fp_, Real(h), begin, end);
  });
}

// alpha~ = 1 / (k h^2) per spring, recomputed only when dt changes or a spring tears (k = 0,
// marked -1); k = inf gives 0, an inextensible constraint. The springs' damping with it.
template <class Real>
void Xpbd<Real>::refresh_compliance(const Model& m, const State& s, double h) {
  if (h == compliance_dt_ && s.broken_count == compliance_broken_) return;
  springs_.any_damping = false;
  for (std::size_t k = 0; k < springs_.spring.size(); ++k) {
    const std::int32_t e = springs_.spring[k];
    if (e < 0) continue;  // padding
    springs_.alpha[k] = s.stiffness[e] > 0.0 ? Real(1.0 / (s.stiffness[e] * h * h)) : Real(-1);
    springs_.damping[k] = Real(s.damping[e]);
    springs_.any_damping = springs_.any_damping || s.damping[e] > 0.0;
  }
  for (std::size_t k = 0; k < hinge_alpha_.size(); ++k)
    hinge_alpha_[k] = m.hinges.stiffness[k] > 0.0 ? 1.0 / (m.hinges.stiffness[k] * h * h) : -1.0;
  compliance_dt_ = h;
  compliance_broken_ = s.broken_count;
}

// v += h g (drag implicit), x_prev = x, and the predicted x + h v into the float positions.
template <class Real>
void Xpbd<Real>::predict(const Model& m, State& s, const StepContext& ctx) {
  const double h = ctx.in.dt, gx = ctx.in.gravity.x(), gy = ctx.in.gravity.y(),
               gz = ctx.in.gravity.z();
  const double ox = origin_.x(), oy = origin_.y(), oz = origin_.z();
  const std::ptrdiff_t n = std::ptrdiff_t(m.particle_count);
#pragma omp for schedule(static)
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    const double w = s.inv_mass[i];
    if (w > 0.0) {
      const double keep = 1.0 / (1.0 + h * ctx.in.drag * m.area[i] * w);  // implicit drag
      s.vx[i] = keep * s.vx[i] + h * gx;
      s.vy[i] = keep * s.vy[i] + h * gy;
      s.vz[i] = keep * s.vz[i] + h * gz;
    }
    px_[i] = s.x[i], py_[i] = s.y[i], pz_[i] = s.z[i];
    Real* q = fp_.at(std::size_t(i));
    q[0] = Real(s.x[i] + h * s.vx[i] - ox);
    q[1] = Real(s.y[i] + h * s.vy[i] - oy);
    q[2] = Real(s.z[i] + h * s.vz[i] - oz);
    q[3] = Real(w);
  }
}

// Contacts as position constraints: push out to the offset surface, then Coulomb friction on
// the step's tangential displacement relative to the collider's surface: undone while within
// mu_s times the normal correction (static), else shortened by mu_k times it.
template <class Real>
void Xpbd<Real>::solve_contacts(const StepContext& ctx) {
  if (!ctx.in.colliders || ctx.in.colliders->empty()) return;
  const detail::ColliderSet& colliders = *ctx.in.colliders;
  const double h = ctx.in.dt;
  const std::ptrdiff_t n = std::ptrdiff_t(px_.size());
#pragma omp for schedule(static)
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    if (inverse_mass(std::int32_t(i)) == Real(0)) continue;
    Vec3 q = packed(std::int32_t(i)) + origin_;
    bool moved = false;
    for (std::size_t c = 0; c < colliders.size(); ++c) {
      if (colliders.point_clear(c, q.x(), q.y(), q.z())) continue;
      const detail::ContactQuery cq = colliders.query(c, q);
      if (cq.phi >= 0.0) continue;
      const Vec3& nn = cq.normal;
      q -= cq.phi * nn;
      moved = true;
      const Vec3 m = q - Vec3(px_[i], py_[i], pz_[i]) - h * cq.velocity;
      const Vec3 t = m - m.dot(nn) * nn;
      const double slide = t.norm();
      if (slide <= 0.0) continue;
      const ColliderSettings& cs = colliders[c].settings();
      const double undo = slide <= cs.static_friction * (-cq.phi)
                              ? 1.0
                              : std::min(1.0, cs.friction * (-cq.phi) / slide);
      q -= undo * t;
    }
    if (!moved) continue;
    q -= origin_;
    Real* f = fp_.at(std::size_t(i));
    f[0] = Real(q.x()), f[1] = Real(q.y()), f[2] = Real(q.z());
  }
}

// The float positions' change since the prediction added to the double positions, and
// v = (x - x_prev) / h, also into the float velocities for the damping pass.
template <class Real>
void Xpbd<Real>::update_velocities(State& s, double h) {
  const double inv_h = 1.0 / h, ox = origin_.x(), oy = origin_.y(), oz = origin_.z();
  const std::ptrdiff_t n = std::ptrdiff_t(s.x.size());
#pragma omp for schedule(static)
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    const double x = s.x[i] + h * s.vx[i], y = s.y[i] + h * s.vy[i], z = s.z[i] + h * s.vz[i];
    const Real* q = fp_.at(std::size_t(i));
    s.x[i] = x + double(q[0] - Real(x - ox));
    s.y[i] = y + double(q[1] - Real(y - oy));
    s.z[i] = z + double(q[2] - Real(z - oz));
    if (q[3] != Real(0)) {  // scripted particles keep their scripted velocity
      s.vx[i] = (s.x[i] - px_[i]) * inv_h;
      s.vy[i] = (s.y[i] - py_[i]) * inv_h;
      s.vz[i] = (s.z[i] - pz_[i]) * inv_h;
    }
    Real* v = &fp_.v[4 * std::size_t(i)];
    v[0] = Real(s.vx[i]), v[1] = Real(s.vy[i]), v[2] = Real(s.vz[i]);
  }
}

// The damping's change of the float velocities added to the double ones.
template <class Real>
void Xpbd<Real>::store_velocities(State& s) {
  const std::ptrdiff_t n = std::ptrdiff_t(s.x.size());
#pragma omp for schedule(static)
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    const Real* v = &fp_.v[4 * std::size_t(i)];
    s.vx[i] += double(v[0] - Real(s.vx[i]));
    s.vy[i] += double(v[1] - Real(s.vy[i]));
    s.vz[i] += double(v[2] - Real(s.vz[i]));
  }
}

// The whole step is one parallel region: every pass below is a work-shared loop whose implicit
// barrier orders it after the one before, so threads are started once per step rather than once
// per colour. Each colour's items, each tether and each particle's contacts touch disjoint
// particles, and a static schedule only splits them: the result is the same for any thread count.
template <class Real>
void Xpbd<Real>::advance(const Model& m, State& s, StepContext& ctx) {
  refresh_compliance(m, s, ctx.in.dt);
  std::fill(springs_.lambda.begin(), springs_.lambda.end(), Real(0));
  std::fill(hinge_lambda_.begin(), hinge_lambda_.end(), 0.0);
  std::fill(angle_lambda_.begin(), angle_lambda_.end(), 0.0);
  const double h = ctx.in.dt;
  if (m.particle_count > 0) origin_ = Vec3(s.x[0], s.y[0], s.z[0]);
  const bool parallel = m.particle_count > kParallelGrain || m.springs.size() > 4 * kParallelGrain;
  const int threads = ctx.in.threads > 0 ? ctx.in.threads : omp_get_max_threads();
#pragma omp parallel num_threads(threads) if (parallel && threads > 1)
  {
    predict(m, s, ctx);
    for (int it = 0; it < iterations_; ++it) {
      solve_contacts(ctx);
      solve_springs();
      for_each_colour(hinges_, [&](std::ptrdiff_t k) { solve_hinge(m, hinges_.order[k]); });
      for_each_colour(angles_, [&](std::ptrdiff_t k) { solve_angle(m, angles_.order[k], h); });
      solve_tethers(s);
    }
    update_velocities(s, h);
    if (springs_.any_damping) {
      damp_springs(h);
      store_velocities(s);
    }
  }
  ctx.report.solver_iterations += iterations_;
  // Tearing reads spring lengths and tensions: the constraint forces of this step, only when
  // they are needed.
  if (ctx.in.need_spring_lengths)
    evaluate_forces(m, s, ctx);
  else
    ctx.have_forces = false;
}

// The constraint force of spring e on its end a is grad C_a lambda / h^2 = u lambda / h^2
// (Macklin et al. 2016, eq. 9 and section 4), so its tension is -lambda / h^2. Unlike k (L - l)
// this is defined for inextensible constraints too.
template <class Real>
void Xpbd<Real>::evaluate_forces(const Model& m, const State& s, StepContext& ctx) {
  const double inv_h2 = 1.0 / (ctx.in.dt * ctx.in.dt);
  const std::ptrdiff_t ne = std::ptrdiff_t(m.springs.size());
#pragma omp parallel for schedule(static) \
    num_threads(ctx.in.threads) if (std::size_t(ne) > kParallelGrain)
  for (std::ptrdiff_t e = 0; e < ne; ++e) {
    const std::int32_t a = m.springs.a[e], b = m.springs.b[e];
    const double dx = s.x[a] - s.x[b], dy = s.y[a] - s.y[b], dz = s.z[a] - s.z[b];
    const double len = std::sqrt(dx * dx + dy * dy + dz * dz);
    const double inv = len > 1e-12 ? 1.0 / len : 0.0;
    const double f =
        double(springs_.lambda[std::size_t(spring_slot_[e])]) * inv_h2;  // along u, on end a
    ctx.spring_length[e] = len;
    ctx.spring_tension[e] = -f;
    ctx.spring_fx[e] = f * dx * inv;
    ctx.spring_fy[e] = f * dy * inv;
    ctx.spring_fz[e] = f * dz * inv;
  }
  // A hinge's constraint force on vertex i is (d theta/d x_i) lambda / h^2, likewise.
  const std::ptrdiff_t nh = std::ptrdiff_t(m.hinges.size());
#pragma omp parallel for schedule(static) \
    num_threads(ctx.in.threads) if (std::size_t(nh) > kParallelGrain)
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
    num_threads(ctx.in.threads) if (std::size_t(na) > kParallelGrain)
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

template class Xpbd<float>;
template class Xpbd<double>;

}  // namespace drape
