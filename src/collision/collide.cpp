// The colliders' rigid motion, and the contact pass every solver ends with.
#include <drape/error.h>

#include "collision/collider.h"

#include <fmt/format.h>
#include <algorithm>

namespace drape::detail {

Collider::Collider(const ColliderSettings& settings, const std::string& base_dir,
                   const std::string& source)
    : settings_(settings), shape_(shape_entry(settings.type).make(settings, {base_dir, source})) {
  base_ = shape_->placement();
  pivot_ = settings_.motion.pivot ? *settings_.motion.pivot : shape_->pivot();
  for (const ColliderKeyframe& k : settings_.motion.keyframes)
    key_rotation_.emplace_back(rotation_xyz(k.rotation));
  bound_centre_ = shape_->bound_centre();
  bound_radius_ = shape_->bound_radius();
}

Pose Collider::pose_at(double t) const {
  const ColliderMotion& m = settings_.motion;
  if (!m.moves()) return base_;
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Vec3 offset = Vec3::Zero();
  if (!m.keyframes.empty()) {
    const auto& k = m.keyframes;
    std::size_t i = 0;
    while (i + 1 < k.size() && k[i + 1].time <= t) ++i;
    if (i + 1 == k.size() || t <= k[i].time) {  // before the first key or after the last
      R = key_rotation_[i].toRotationMatrix();
      offset = k[i].offset;
    } else {
      const double s = (t - k[i].time) / (k[i + 1].time - k[i].time);
      R = key_rotation_[i].slerp(s, key_rotation_[i + 1]).toRotationMatrix();
      offset = (1.0 - s) * k[i].offset + s * k[i + 1].offset;
    }
  } else {
    const double tau = std::clamp(t, m.start, m.end) - m.start;
    const double w = m.angular_velocity.norm();
    if (w > 0.0) R = Eigen::AngleAxisd(w * tau, m.angular_velocity / w).toRotationMatrix();
    offset = m.velocity * tau;
  }
  const Pose motion{R, pivot_ - R * pivot_ + offset};  // about the pivot, then translated
  return base_.then(motion);
}

ColliderSet::ColliderSet(const std::vector<ColliderSettings>& colliders,
                         const std::string& base_dir, const std::string& source) {
  for (const ColliderSettings& c : colliders) colliders_.emplace_back(c, base_dir, source);
  clearance_.resize(colliders_.size());
  begin_step(0.0, 0.0);
}

void ColliderSet::begin_step(double t0, double t1) {
  pose0_.resize(colliders_.size());
  pose1_.resize(colliders_.size());
  bound1_.resize(colliders_.size());
  quick_.assign(colliders_.size(), QuickTest{});
  for (std::size_t c = 0; c < colliders_.size(); ++c) {
    pose0_[c] = colliders_[c].pose_at(t0);
    pose1_[c] = colliders_[c].pose_at(t1);
    const Collider& col = colliders_[c];
    // Slack of a micrometre so that rounding never hides a contact at the bound itself.
    const double r = col.bound_radius() + col.settings().thickness + 1e-6;
    bound1_[c] << pose1_[c].apply(col.bound_centre()), std::isfinite(r) ? r * r : r;
    if (col.moves()) continue;
    if (std::isfinite(r)) {
      quick_[c] = {QuickTest::Kind::kBall, bound1_[c][0], bound1_[c][1], bound1_[c][2], r * r};
    } else if (col.settings().type == ColliderType::kPlane) {
      const Vec3 n = pose1_[c].R * col.settings().normal;
      quick_[c] = {QuickTest::Kind::kAbovePlane, n.x(), n.y(), n.z(),
                   n.dot(pose1_[c].t) + col.settings().thickness + 1e-6};
    }
  }
  dt_ = t1 - t0;
}

ContactQuery ColliderSet::query(std::size_t c, const Vec3& x) const {
  const Collider& col = colliders_[c];
  const Vec3 local = pose1_[c].inverse(x);
  const SurfaceQuery q = col.local(local);
  const Vec3 velocity =
      dt_ > 0.0 && col.moves() ? Vec3((x - pose0_[c].apply(local)) / dt_) : Vec3(Vec3::Zero());
  return {q.distance - col.settings().thickness, pose1_[c].R * q.normal, velocity};
}

namespace {

// True when the segment a -> b keeps farther than sqrt(r2) from the centre c: the point of the
// segment nearest c is outside the ball.
bool segment_outside_ball(double ax, double ay, double az, double bx, double by, double bz,
                          double cx, double cy, double cz, double r2) {
  const double px = bx - ax, py = by - ay, pz = bz - az;
  const double qx = cx - ax, qy = cy - ay, qz = cz - az;
  const double len2 = px * px + py * py + pz * pz;
  const double t = len2 > 0.0 ? std::clamp((qx * px + qy * py + qz * pz) / len2, 0.0, 1.0) : 0.0;
  const double dx = qx - t * px, dy = qy - t * py, dz = qz - t * pz;
  return dx * dx + dy * dy + dz * dz > r2;
}

}  // namespace

bool ColliderSet::path_clear(std::size_t c, double ax, double ay, double az, double bx, double by,
                             double bz) const {
  const QuickTest& q = quick_[c];
  // A half-space is convex: both ends above it keeps the path above it.
  if (q.kind == QuickTest::Kind::kAbovePlane)
    return q.x * ax + q.y * ay + q.z * az > q.r && q.x * bx + q.y * by + q.z * bz > q.r;
  return q.kind == QuickTest::Kind::kBall &&
         segment_outside_ball(ax, ay, az, bx, by, bz, q.x, q.y, q.z, q.r);
}

void ColliderSet::collide(State& s, const std::vector<double>& px, const std::vector<double>& py,
                          const std::vector<double>& pz, bool continuous, int threads) {
  const std::size_t n = s.x.size();
  for (std::size_t c = 0; c < colliders_.size(); ++c)
    if (colliders_[c].cached() && clearance_[c].size() != n)
      clearance_[c].resize(n, Eigen::Vector4d(0.0, 0.0, 0.0, -1.0));  // -1: not measured
  const std::ptrdiff_t count = std::ptrdiff_t(n);
  // Where two colliders meet (a sphere resting on the ground) pushing out of one can push into
  // the other; a second pass settles such particles. Each pass is a projection, so it converges.
  const int passes = colliders_.size() > 1 ? 2 : 1;
#pragma omp parallel for schedule(static) num_threads(threads) if (n > kCollideGrain)
  for (std::ptrdiff_t i = 0; i < count; ++i) {
    if (s.inv_mass[i] == 0.0) continue;
    const Vec3 p0(px[i], py[i], pz[i]);
    for (int pass = 0; pass < passes; ++pass)
      for (std::size_t c = 0; c < colliders_.size(); ++c) {
        if (path_clear(c, px[i], py[i], pz[i], s.x[i], s.y[i], s.z[i])) continue;
        collide_one(c, s, std::size_t(i), p0, continuous && pass == 0);
      }
  }
}

void ColliderSet::collide_some(State& s, const std::vector<double>& px,
                               const std::vector<double>& py, const std::vector<double>& pz,
                               const std::vector<std::int32_t>& particles) {
  for (std::int32_t i : particles) {
    if (s.inv_mass[i] == 0.0) continue;
    for (std::size_t c = 0; c < colliders_.size(); ++c)
      collide_one(c, s, std::size_t(i), Vec3(px[i], py[i], pz[i]), false);
  }
}

namespace {

// Whether the path a -> b, in a collider's frame, stays outside the bounding sphere of the
// offset shape: then it cannot touch it.
bool outside_bound(const Collider& col, const Vec3& a, const Vec3& b) {
  const double reach = col.bound_radius() + col.settings().thickness + 1e-6;
  const Vec3& o = col.bound_centre();
  return std::isfinite(reach) && segment_outside_ball(a.x(), a.y(), a.z(), b.x(), b.y(), b.z(),
                                                      o.x(), o.y(), o.z(), reach * reach);
}

// Whether the whole path a -> b lies inside the cached clearance ball (centre xyz, radius w):
// then it is in free space. Otherwise `clear_a` is the lower bound on the offset distance at a
// that the ball gives.
bool inside_clearance(const Eigen::Vector4d& cache, const Vec3& a, const Vec3& b, double& clear_a) {
  const Vec3 centre = cache.head<3>();
  const double ra = (a - centre).norm(), rb = (b - centre).norm();
  if (ra < cache[3] && rb < cache[3]) return true;
  clear_a = cache[3] - ra;
  return false;
}

// Where a particle's path ends in a collider's frame, and the contact found there.
struct PathEnd {
  Vec3 b;          // the end point; where the sweep found an entry, moved back to it
  SurfaceQuery q;  // the shape's query at b
  double phi;      // offset distance at b: < 0 inside the thickness
  Vec3 n;          // the normal to push out along
  bool contact;
};

// Swept test (conservative advancement: the distance field is 1-Lipschitz, so a step of phi
// along the path cannot cross the surface). It matters when the path could reach the offset
// surface and b was not caught on the side it came from: b outside again (passed through a
// thin shape) or inside but nearer to another face (would be pushed out through the far side).
void sweep_path(const Collider& col, const Vec3& a, const Vec3& path, double length, double clear_a,
                PathEnd& end) {
  const double thickness = col.settings().thickness;
  const Vec3 dir = path / length;
  const double tol = 1e-4 * thickness + 1e-9;
  double t = std::max(clear_a, 0.0);
  for (int it = 0; it < 64 && t < length; ++it) {
    const Vec3 p = a + t * dir;
    const SurfaceQuery h = col.local(p);
    const double ph = h.distance - thickness;
    if (ph > tol) {
      t += ph;
      continue;
    }
    if (h.normal.dot(dir) >= 0.0) {  // grazing or leaving: not an entry, look further on
      t += std::max(tol, 10.0 * std::abs(ph));
      continue;
    }
    if (end.contact && end.q.normal.dot(h.normal) > 0.0) break;  // caught on the side it came from
    // Entered at p: stop there, keeping the motion along the surface.
    const Vec3 rest = end.b - p;
    end.b = p + (rest - rest.dot(h.normal) * h.normal);
    end.q = col.local(end.b);
    end.phi = end.q.distance - thickness;
    end.n = end.q.normal.dot(h.normal) > 0.0 ? end.q.normal : h.normal;
    if (end.q.normal.dot(h.normal) <= 0.0) end.b = p, end.phi = 0.0;
    end.contact = true;
    break;
  }
}

}  // namespace

// One particle against one collider, in the collider's frame, where the collider stands still:
// the particle moves from a (its start, seen from the start pose) to b (its end, seen from the
// end pose), so the path a -> b is the motion relative to the collider.
void ColliderSet::collide_one(std::size_t c, State& s, std::size_t i, const Vec3& p0,
                              bool continuous) {
  const Collider& col = colliders_[c];
  const double thickness = col.settings().thickness;
  const Vec3 a = pose0_[c].inverse(p0);
  const Vec3 b = pose1_[c].inverse(Vec3(s.x[i], s.y[i], s.z[i]));
  const Vec3 path = b - a;
  const double length = path.norm();
  if (outside_bound(col, a, b)) return;

  // A path shorter than the thickness cannot cross the offset shape, which is at least twice
  // the thickness thick: the discrete test at b is then exact. Longer paths are swept.
  const bool sweep = continuous && length > thickness;
  // A lower bound of the offset distance at a: from the cached clearance ball, or measured.
  double clear_a = 0.0;
  Eigen::Vector4d* cache = col.cached() ? &clearance_[c][i] : nullptr;
  if (cache && (*cache)[3] > 0.0) {
    if (inside_clearance(*cache, a, b, clear_a)) return;  // the whole path is in free space
  } else if (sweep) {
    clear_a = col.local(a).distance - thickness;
  }

  PathEnd end{b, col.local(b), 0.0, Vec3::Zero(), false};
  end.phi = end.q.distance - thickness;
  end.n = end.q.normal;
  end.contact = end.phi < 0.0;
  if (sweep && clear_a > -thickness && length > clear_a)
    sweep_path(col, a, path, length, clear_a, end);
  if (!end.contact) {
    if (cache) *cache = Eigen::Vector4d(end.b.x(), end.b.y(), end.b.z(), end.phi);
    return;
  }
  if (cache) (*cache)[3] = -1.0;
  respond(c, s, i, a, end.b, end.n, end.phi);
}

// Push out along n, then friction on the motion relative to the collider (position level,
// as in Macklin et al. 2014, "Unified particle physics", eq. 24: static friction undoes the
// tangential motion, kinetic friction shortens it by mu_k times the normal correction); a, b
// and n in the collider's frame, phi the offset distance at b.
void ColliderSet::respond(std::size_t c, State& s, std::size_t i, const Vec3& a, Vec3 b,
                          const Vec3& n, double phi) const {
  const Collider& col = colliders_[c];
  const ColliderSettings& cs = col.settings();
  const double push = std::max(0.0, -phi);
  b += push * n;
  const Pose& P1 = pose1_[c];
  const Vec3 nw = P1.R * n;
  const Vec3 x = P1.apply(b);
  const Vec3 surface_v =
      dt_ > 0.0 && col.moves() ? Vec3((x - pose0_[c].apply(b)) / dt_) : Vec3(Vec3::Zero());
  Vec3 v_rel = Vec3(s.vx[i], s.vy[i], s.vz[i]) - surface_v;
  const double vn = v_rel.dot(nw);
  // The normal "impulse" as a displacement: the push, or stopping the approach, whichever is
  // larger (Bridson, Fedkiw & Anderson 2002, eq. 2, in position form).
  const double j = std::max(push, -std::min(vn, 0.0) * (1.0 + cs.restitution) * dt_);
  const Vec3 slide = (b - a) - (b - a).dot(n) * n;  // relative tangential motion this step
  const double slide_len = slide.norm();
  Vec3 vt = v_rel - vn * nw;
  const double vt_len = vt.norm();
  // Sticking needs both the step's motion and the velocity (which the next step's motion comes
  // from, for integrators that move with the old velocity) within the static cone.
  if (std::max(slide_len, vt_len * dt_) <= cs.static_friction * j) {
    b -= slide;
    vt.setZero();
  } else if (slide_len > 0.0) {
    b -= std::min(1.0, cs.friction * j / slide_len) * slide;
    if (vt_len > 0.0 && dt_ > 0.0) vt *= std::max(0.0, 1.0 - cs.friction * j / (dt_ * vt_len));
  }
  const double vn_new = vn < 0.0 ? -cs.restitution * vn : vn;
  const Vec3 v = surface_v + vt + vn_new * nw;
  const Vec3 out = P1.apply(b);
  s.x[i] = out.x(), s.y[i] = out.y(), s.z[i] = out.z();
  s.vx[i] = v.x(), s.vy[i] = v.y(), s.vz[i] = v.z();
}

std::size_t ColliderSet::count_penetrations(const State& s) const {
  std::size_t total = 0;
  for (std::size_t c = 0; c < colliders_.size(); ++c)
    for (std::size_t i = 0; i < s.x.size(); ++i)
      if (s.inv_mass[i] != 0.0 &&
          colliders_[c].local(pose1_[c].inverse(Vec3(s.x[i], s.y[i], s.z[i]))).distance < -1e-9)
        ++total;
  return total;
}

}  // namespace drape::detail
