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

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>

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

// Within the step's parallel region (or serially outside one): each colour's items shared out
// among the threads, the overflow colour on one thread, a barrier after each colour. `kernel(k)`
// takes a position in the colour order.
template <class Kernel>
void for_each_colour(const Xpbd::Colouring& groups, Kernel kernel) {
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

}  // namespace

void Xpbd::prepare(const Model& model, const Kinematics& kinematics, StepContext& ctx) {
  const std::size_t n = model.particle_count, e = model.springs.size(), nh = model.hinges.size();
  springs_ = colour_greedy(n, e, [&](std::size_t k, std::int32_t* v) {
    v[0] = model.springs.a[k], v[1] = model.springs.b[k];
    return 2;
  });
  // Within a colour, springs by their first particle: a sweep then walks the particles in order.
  for (std::size_t c = 0; c + 1 < springs_.offset.size(); ++c) {
    if (int(c) == springs_.serial) continue;  // the overflow colour keeps its Gauss-Seidel order
    const auto first = [&](std::int32_t k) {
      return std::min(model.springs.a[std::size_t(k)], model.springs.b[std::size_t(k)]);
    };
    std::stable_sort(springs_.order.begin() + springs_.offset[c],
                     springs_.order.begin() + springs_.offset[c + 1],
                     [&](std::int32_t i, std::int32_t j) { return first(i) < first(j); });
  }
  spring_slot_.assign(e, 0);
  slot_a_.resize(e), slot_b_.resize(e), slot_rest_.resize(e);
  for (std::size_t k = 0; k < e; ++k) {
    const auto sp = std::size_t(springs_.order[k]);
    spring_slot_[sp] = std::int32_t(k);
    slot_a_[k] = model.springs.a[sp], slot_b_[k] = model.springs.b[sp];
    slot_rest_[k] = model.springs.rest[sp];
  }
  slot_alpha_.assign(e, 0.0);
  slot_damping_.assign(e, 0.0);
  slot_lambda_.assign(e, 0.0);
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
  pos_.assign(4 * n, 0.0);
  vel_.assign(4 * n, 0.0);
  build_tethers(model, kinematics, ctx);
}

// Long-range attachments (Kim, Chentanez & Mueller 2012): each particle is tied to the pinned
// or scripted particles (to all of them when there are at most kMaxAnchors, else to the nearest
// along the cloth) and may be no farther from each than their distance at rest. On a whole
// rectangular sheet (flat and convex) that distance is the straight one; on a shaped or mesh
// cloth it is the shortest path along the structural and shear springs, longer than the true
// geodesic (so the tether is slack, never too tight). Two pins as far apart as the cloth between
// them is long then hold that edge straight, which no number of sweeps can do.
void Xpbd::build_tethers(const Model& m, const Kinematics& kinematics, const StepContext& ctx) {
  constexpr std::size_t kMaxAnchors = 8;
  tether_begin_.clear(), tether_particle_.clear(), tether_anchor_.clear(), tether_length_.clear();
  if (!tethers_) return;
  const std::size_t n = m.particle_count;
  const std::vector<std::int32_t> anchors = kinematics.anchors();
  if (anchors.empty()) return;
  // Shortest paths along the springs from a set of sources: distance and nearest source.
  const auto dijkstra = [&](const std::vector<std::int32_t>& sources, std::vector<double>& dist,
                            std::vector<std::int32_t>& source) {
    dist.assign(n, std::numeric_limits<double>::infinity());
    source.assign(n, -1);
    using Entry = std::pair<double, std::int32_t>;
    std::priority_queue<Entry, std::vector<Entry>, std::greater<>> queue;
    for (std::int32_t p : sources) {
      dist[std::size_t(p)] = 0.0, source[std::size_t(p)] = p;
      queue.emplace(0.0, p);
    }
    while (!queue.empty()) {
      const auto [d, i] = queue.top();
      queue.pop();
      if (d > dist[std::size_t(i)]) continue;
      for (std::int32_t k = ctx.adjacency_offset[std::size_t(i)];
           k < ctx.adjacency_offset[std::size_t(i) + 1]; ++k) {
        const auto e = std::size_t(ctx.adjacency[std::size_t(k)] >> 1);
        if (m.springs.kind[e] == SpringKind::kBending) continue;
        const std::int32_t j = m.springs.a[e] == i ? m.springs.b[e] : m.springs.a[e];
        const double dj = d + m.springs.rest[e];
        if (dj < dist[std::size_t(j)]) {
          dist[std::size_t(j)] = dj, source[std::size_t(j)] = source[std::size_t(i)];
          queue.emplace(dj, j);
        }
      }
    }
  };
  // Per particle, its anchors and the rest distance to each (inf: not connected).
  const bool all = anchors.size() <= kMaxAnchors;
  const std::size_t per = all ? anchors.size() : 1;
  std::vector<std::int32_t> anchor(n * per, -1);
  std::vector<double> length(n * per, std::numeric_limits<double>::infinity());
  std::vector<double> dist;
  std::vector<std::int32_t> source;
  for (std::size_t a = 0; a < per; ++a) {
    dijkstra(all ? std::vector<std::int32_t>{anchors[a]} : anchors, dist, source);
    for (std::size_t i = 0; i < n; ++i)
      anchor[i * per + a] = source[i], length[i * per + a] = dist[i];
  }
  const bool convex = m.grid_nu > 0 && m.grid_index.empty();
  std::vector<std::uint8_t> is_anchor(n, 0);
  for (std::int32_t p : anchors) is_anchor[std::size_t(p)] = 1;
  for (std::size_t i = 0; i < n; ++i) {
    if (is_anchor[i]) continue;
    bool first = true;
    for (std::size_t a = 0; a < per; ++a) {
      const std::int32_t p = anchor[i * per + a];
      if (p < 0) continue;
      const auto q = std::size_t(p);
      const double straight = std::hypot(m.rest_x[i] - m.rest_x[q], m.rest_y[i] - m.rest_y[q],
                                         m.rest_z[i] - m.rest_z[q]);
      if (first) {
        tether_begin_.push_back(std::int32_t(tether_anchor_.size()));
        tether_particle_.push_back(std::int32_t(i));
        first = false;
      }
      tether_anchor_.push_back(p);
      tether_length_.push_back(convex ? straight : length[i * per + a]);
    }
  }
  tether_begin_.push_back(std::int32_t(tether_anchor_.size()));
}

// The distance constraints, colour by colour (Macklin et al. 2016, eq. 18), on the packed
// particles: both ends of a spring are then two cache lines, not eight.
void Xpbd::solve_springs() {
  const std::int32_t* __restrict sa = slot_a_.data();
  const std::int32_t* __restrict sb = slot_b_.data();
  const double* __restrict rest = slot_rest_.data();
  const double* __restrict alpha = slot_alpha_.data();  // 1 / (k h^2), 0 = inextensible
  double* __restrict lambda = slot_lambda_.data();
  double* __restrict p = pos_.data();
  for_each_colour(springs_, [&](std::ptrdiff_t k) {
    if (alpha[k] < 0.0) return;  // torn, or no stiffness for this kind
    double* __restrict pa = p + 4 * sa[k];
    double* __restrict pb = p + 4 * sb[k];
    const double wa = pa[3], wb = pb[3];
    if (wa + wb == 0.0) return;
    const double dx = pa[0] - pb[0], dy = pa[1] - pb[1], dz = pa[2] - pb[2];
    const double len = std::sqrt(dx * dx + dy * dy + dz * dz);
    if (len < 1e-12) return;
    const double c = len - rest[k];
    // dl * u = g * d: one division for the multiplier's step and the direction.
    const double g = (-c - alpha[k] * lambda[k]) / ((wa + wb + alpha[k]) * len);
    lambda[k] += g * len;
    pa[0] += wa * g * dx, pa[1] += wa * g * dy, pa[2] += wa * g * dz;
    pb[0] -= wb * g * dx, pb[1] -= wb * g * dy, pb[2] -= wb * g * dz;
  });
}

// Tethers are one-sided: a particle beyond its tether's length is put back on the sphere of
// that radius about the anchor, which does not move (inverse mass 0). Each tether moves one
// particle, so they run in parallel. They hold while the pins do and until the first tear (a
// cut changes the distances along the cloth).
void Xpbd::solve_tethers(const State& s) {
  if (tether_anchor_.empty() || s.broken_count > 0) return;
  const std::ptrdiff_t groups = std::ptrdiff_t(tether_begin_.size()) - 1;
  double* __restrict p = pos_.data();
#pragma omp for schedule(static)
  for (std::ptrdiff_t g = 0; g < groups; ++g) {  // one particle's tethers, in order
    double* __restrict pi = p + 4 * tether_particle_[std::size_t(g)];
    for (std::int32_t k = tether_begin_[std::size_t(g)]; k < tether_begin_[std::size_t(g) + 1];
         ++k) {
      const double* __restrict pa = p + 4 * tether_anchor_[std::size_t(k)];
      if (pi[3] == 0.0) break;     // the particle is held itself
      if (pa[3] != 0.0) continue;  // the pin let go
      const double dx = pi[0] - pa[0], dy = pi[1] - pa[1], dz = pi[2] - pa[2];
      const double len2 = dx * dx + dy * dy + dz * dz, l = tether_length_[std::size_t(k)];
      if (len2 <= l * l) continue;
      const double scale = l / std::sqrt(len2);
      pi[0] = pa[0] + scale * dx, pi[1] = pa[1] + scale * dy, pi[2] = pa[2] + scale * dz;
    }
  }
}

// The bending constraint C = theta - theta0 of a hinge, with compliance 1/k (Macklin et al.
// 2016, eq. 18 with the gradient of model/dihedral.h).
void Xpbd::solve_hinge(const Model& m, std::int32_t h) {
  const double alpha = hinge_alpha_[h];
  if (alpha < 0.0) return;
  const std::int32_t v[4] = {m.hinges.a[h], m.hinges.b[h], m.hinges.c[h], m.hinges.d[h]};
  Vec3 x[4], g[4];
  for (int k = 0; k < 4; ++k) x[k] = packed(v[k]);
  double theta = 0.0;
  if (!detail::dihedral(x[0], x[1], x[2], x[3], theta, g)) return;
  double w = 0.0;
  for (int k = 0; k < 4; ++k) w += pos_[4 * std::size_t(v[k]) + 3] * g[k].squaredNorm();
  if (w == 0.0) return;
  const double dl = (-(theta - m.hinges.rest_angle[h]) - alpha * hinge_lambda_[h]) / (w + alpha);
  hinge_lambda_[h] += dl;
  for (int k = 0; k < 4; ++k) {
    const double step = pos_[4 * std::size_t(v[k]) + 3] * dl;
    double* q = &pos_[4 * std::size_t(v[k])];
    q[0] += step * g[k].x(), q[1] += step * g[k].y(), q[2] += step * g[k].z();
  }
}

// An angle spring as three scalar constraints, the components of r = t2 - t1, each with
// compliance 1/k and its own multiplier, solved one after the other (Gauss-Seidel).
void Xpbd::solve_angle(const Model& m, std::int32_t k, double h) {
  const double stiffness = m.angles.stiffness[k];
  if (!(stiffness > 0.0)) return;
  const double alpha = 1.0 / (stiffness * h * h);
  const std::int32_t v[3] = {m.angles.a[k], m.angles.b[k], m.angles.c[k]};
  const double w[3] = {pos_[4 * std::size_t(v[0]) + 3], pos_[4 * std::size_t(v[1]) + 3],
                       pos_[4 * std::size_t(v[2]) + 3]};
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
    for (int j = 0; j < 3; ++j) {
      const double step = w[j] * dl;
      double* q = &pos_[4 * std::size_t(v[j])];
      q[0] += step * g[j].x(), q[1] += step * g[j].y(), q[2] += step * g[j].z();
    }
  }
}

// Backward Euler of each spring's damping force on its two ends alone: the relative velocity
// along the spring is multiplied by 1 / (1 + c h (w_a + w_b)), stable for any c and h.
void Xpbd::damp_springs(double h) {
  const std::int32_t* __restrict sa = slot_a_.data();
  const std::int32_t* __restrict sb = slot_b_.data();
  const double* __restrict damping = slot_damping_.data();
  const double* __restrict p = pos_.data();
  double* __restrict v = vel_.data();
  for_each_colour(springs_, [&](std::ptrdiff_t k) {
    const double c = damping[k];
    if (c <= 0.0) return;
    const std::ptrdiff_t a = 4 * std::ptrdiff_t(sa[k]), b = 4 * std::ptrdiff_t(sb[k]);
    const double wa = p[a + 3], wb = p[b + 3], w = wa + wb;
    if (w == 0.0) return;
    const double dx = p[a] - p[b], dy = p[a + 1] - p[b + 1], dz = p[a + 2] - p[b + 2];
    const double len2 = dx * dx + dy * dy + dz * dz;
    if (len2 < 1e-24) return;
    // With d unnormalised, (v_rel . d) d / |d|^2 is the relative velocity along the spring: no
    // square root needed.
    const double rel = (v[a] - v[b]) * dx + (v[a + 1] - v[b + 1]) * dy + (v[a + 2] - v[b + 2]) * dz;
    const double q = -rel * c * h / ((1.0 + c * h * w) * len2);
    v[a] += wa * q * dx, v[a + 1] += wa * q * dy, v[a + 2] += wa * q * dz;
    v[b] -= wb * q * dx, v[b + 1] -= wb * q * dy, v[b + 2] -= wb * q * dz;
  });
}

// alpha~ = 1 / (k h^2) per spring, recomputed only when dt changes or a spring tears (k = 0,
// marked -1); k = inf gives 0, an inextensible constraint. The springs' damping with it.
void Xpbd::refresh_compliance(const Model& m, const State& s, double h) {
  if (h == compliance_dt_ && s.broken_count == compliance_broken_) return;
  for (std::size_t k = 0; k < slot_alpha_.size(); ++k) {
    const auto e = std::size_t(springs_.order[k]);
    slot_alpha_[k] = s.stiffness[e] > 0.0 ? 1.0 / (s.stiffness[e] * h * h) : -1.0;
    slot_damping_[k] = s.damping[e];
  }
  for (std::size_t k = 0; k < hinge_alpha_.size(); ++k)
    hinge_alpha_[k] = m.hinges.stiffness[k] > 0.0 ? 1.0 / (m.hinges.stiffness[k] * h * h) : -1.0;
  compliance_dt_ = h;
  compliance_broken_ = s.broken_count;
}

void Xpbd::predict(const Model& m, State& s, const StepContext& ctx) {
  const double h = ctx.dt, gx = ctx.gravity.x(), gy = ctx.gravity.y(), gz = ctx.gravity.z();
  const std::ptrdiff_t n = std::ptrdiff_t(m.particle_count);
#pragma omp for schedule(static)
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    const double w = s.inv_mass[i];
    if (w > 0.0) {
      const double keep = 1.0 / (1.0 + h * ctx.drag * m.area[i] * w);  // implicit drag
      s.vx[i] = keep * s.vx[i] + h * gx;
      s.vy[i] = keep * s.vy[i] + h * gy;
      s.vz[i] = keep * s.vz[i] + h * gz;
    }
    px_[i] = s.x[i], py_[i] = s.y[i], pz_[i] = s.z[i];
    double* q = &pos_[4 * std::size_t(i)];
    q[0] = s.x[i] + h * s.vx[i];
    q[1] = s.y[i] + h * s.vy[i];
    q[2] = s.z[i] + h * s.vz[i];
    q[3] = w;
  }
}

// Contacts as position constraints: push out to the offset surface, then Coulomb friction on
// the step's tangential displacement relative to the collider's surface: undone while within
// mu_s times the normal correction (static), else shortened by mu_k times it.
void Xpbd::solve_contacts(const StepContext& ctx) {
  if (!ctx.colliders || ctx.colliders->empty()) return;
  const detail::ColliderSet& colliders = *ctx.colliders;
  const double h = ctx.dt;
  const std::ptrdiff_t n = std::ptrdiff_t(px_.size());
#pragma omp for schedule(static)
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    double* q = &pos_[4 * std::size_t(i)];
    if (q[3] == 0.0) continue;
    for (std::size_t c = 0; c < colliders.size(); ++c) {
      if (colliders.point_clear(c, q[0], q[1], q[2])) continue;
      const detail::ContactQuery cq = colliders.query(c, Vec3(q[0], q[1], q[2]));
      if (cq.phi >= 0.0) continue;
      const Vec3& nn = cq.normal;
      q[0] -= cq.phi * nn.x(), q[1] -= cq.phi * nn.y(), q[2] -= cq.phi * nn.z();
      const Vec3 m = Vec3(q[0] - px_[i], q[1] - py_[i], q[2] - pz_[i]) - h * cq.velocity;
      const Vec3 t = m - m.dot(nn) * nn;
      const double slide = t.norm();
      if (slide <= 0.0) continue;
      const ColliderSettings& cs = colliders[c].settings();
      const double undo = slide <= cs.static_friction * (-cq.phi)
                              ? 1.0
                              : std::min(1.0, cs.friction * (-cq.phi) / slide);
      q[0] -= undo * t.x(), q[1] -= undo * t.y(), q[2] -= undo * t.z();
    }
  }
}

// Positions back into the state, and v = (x - x_prev) / h into the packed velocities.
void Xpbd::update_velocities(State& s, double h) {
  const double inv_h = 1.0 / h;
  const std::ptrdiff_t n = std::ptrdiff_t(s.x.size());
#pragma omp for schedule(static)
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    const double* q = &pos_[4 * std::size_t(i)];
    double* v = &vel_[4 * std::size_t(i)];
    s.x[i] = q[0], s.y[i] = q[1], s.z[i] = q[2];
    if (q[3] == 0.0) {  // scripted particles keep their scripted velocity
      v[0] = s.vx[i], v[1] = s.vy[i], v[2] = s.vz[i];
      continue;
    }
    v[0] = (q[0] - px_[i]) * inv_h;
    v[1] = (q[1] - py_[i]) * inv_h;
    v[2] = (q[2] - pz_[i]) * inv_h;
  }
}

// The damped velocities back into the state.
void Xpbd::store_velocities(State& s) {
  const std::ptrdiff_t n = std::ptrdiff_t(s.x.size());
#pragma omp for schedule(static)
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    const double* v = &vel_[4 * std::size_t(i)];
    s.vx[i] = v[0], s.vy[i] = v[1], s.vz[i] = v[2];
  }
}

// The whole step is one parallel region: every pass below is a work-shared loop whose implicit
// barrier orders it after the one before, so threads are started once per step rather than once
// per colour. Each colour's items, each tether and each particle's contacts touch disjoint
// particles, and a static schedule only splits them: the result is the same for any thread count.
void Xpbd::advance(const Model& m, State& s, StepContext& ctx) {
  refresh_compliance(m, s, ctx.dt);
  std::fill(slot_lambda_.begin(), slot_lambda_.end(), 0.0);
  std::fill(hinge_lambda_.begin(), hinge_lambda_.end(), 0.0);
  std::fill(angle_lambda_.begin(), angle_lambda_.end(), 0.0);
  const double h = ctx.dt;
  const bool parallel = m.particle_count > kParallelGrain || m.springs.size() > 4 * kParallelGrain;
#pragma omp parallel num_threads(ctx.threads) if (parallel)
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
    damp_springs(h);
    store_velocities(s);
  }
  ctx.solver_iterations += iterations_;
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
    const double f = slot_lambda_[std::size_t(spring_slot_[e])] * inv_h2;  // along u, on end a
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
