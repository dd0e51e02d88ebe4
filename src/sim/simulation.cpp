// The step, as a table of contents: kinematics -> solve (forces + integrate) -> collide -> tear.
#include <drape/error.h>
#include <drape/simulation.h>

#include "collision/collider.h"
#include "collision/self.h"
#include "model/angle_spring.h"
#include "model/dihedral.h"
#include "solvers/solver.h"
#include "tearing/progressive.h"
#include "tearing/split.h"
#include "tearing/threshold.h"

#include <fmt/format.h>
#include <algorithm>
#include <chrono>
#include <cmath>

namespace drape {

int substeps_for_grid(const Settings& scene, int n) {
  if (!scene.cloth.is_grid()) return scene.simulation.substeps;
  const int base = std::max(scene.cloth.nu, scene.cloth.nv) - 1;
  return std::max(1, int(std::ceil(scene.simulation.substeps * double(n - 1) / double(base))));
}

int SimulationSettings::frame_count() const {
  return std::max(1, int(std::lround(duration * fps)));
}

Simulation::Simulation(Settings settings)
    : settings_(std::move(settings)),
      model_(build_model(settings_)),
      state_(State::from_model(model_)),
      solver_(make_solver(settings_.simulation.solver)),
      context_(std::make_unique<StepContext>()) {
  context_->allocate(model_);
  context_->dt = settings_.simulation.dt();
  context_->gravity = settings_.simulation.gravity;
  context_->drag = settings_.material.drag;
  context_->threads = settings_.simulation.threads;
  colliders_ = std::make_unique<detail::ColliderSet>(settings_.colliders, settings_.base_dir,
                                                     settings_.source);
  context_->colliders = colliders_.get();
  if (settings_.collision.self)
    self_ = std::make_unique<detail::SelfCollision>(model_, settings_.collision);
  context_->cg_tolerance = settings_.simulation.cg_tolerance;
  context_->cg_max_iterations = settings_.simulation.cg_max_iterations;
  context_->iterations = settings_.simulation.iterations;
  context_->tethers = settings_.simulation.tethers;
  context_->need_spring_lengths =
      settings_.tearing.enabled && settings_.tearing.model == TearingModel::kThreshold;
  solver_->prepare(model_, *context_);
  driven_.assign(model_.particle_count, 0);
  for (std::int32_t p : model_.pinned) state_.inv_mass[p] = 0.0;
  const Vec3& v0 = settings_.cloth.velocity;
  for (std::size_t i = 0; i < model_.particle_count; ++i)
    if (state_.inv_mass[i] != 0.0)
      state_.vx[i] = v0.x(), state_.vy[i] = v0.y(), state_.vz[i] = v0.z();

  // A blow-up is kinetic energy far beyond anything the scene can supply: the work gravity can
  // do over the sheet's extent plus a few metres, and the scripted motions' kinetic energy.
  double extent = 0.0;
  for (std::size_t i = 0; i < model_.particle_count; ++i)
    extent = std::max({extent, std::abs(model_.rest_x[i]), std::abs(model_.rest_y[i]),
                       std::abs(model_.rest_z[i])});
  // The fastest a rigid motion moves a point within the scene's extent.
  const auto rigid_speed = [extent](const Vec3& velocity, const Vec3& angular) {
    return velocity.norm() + angular.norm() * (2.0 * extent + 1.0);
  };
  double fastest = settings_.cloth.velocity.norm();
  for (const Model::Motion& m : model_.motions)
    fastest = std::max(fastest, rigid_speed(m.velocity, m.angular_velocity));
  for (const ColliderSettings& c : settings_.colliders) {  // a moving collider can fling cloth
    const ColliderMotion& m = c.motion;
    fastest = std::max(fastest, 2.0 * rigid_speed(m.velocity, m.angular_velocity));
    for (std::size_t k = 1; k < m.keyframes.size(); ++k)
      fastest = std::max(fastest, 2.0 * (m.keyframes[k].offset - m.keyframes[k - 1].offset).norm() /
                                      (m.keyframes[k].time - m.keyframes[k - 1].time));
  }
  const double g = settings_.simulation.gravity.norm();
  const bool progressive =
      settings_.tearing.enabled && settings_.tearing.model == TearingModel::kProgressive;
  if (progressive || !settings_.cuts.empty())
    splitter_ = std::make_unique<detail::Splitter>(model_);
  if (progressive) progressive_ = std::make_unique<detail::ProgressiveTearing>(model_, settings_);
  std::stable_sort(settings_.cuts.begin(), settings_.cuts.end(),
                   [](const CutSettings& a, const CutSettings& b) { return a.time < b.time; });
  fastest = std::max(fastest, kGrabSpeed);  // the viewer's hand
  energy_limit_ = 1e3 * model_.total_mass * (g * (2.0 * extent + 10.0) + fastest * fastest + 1.0);
}

Simulation::~Simulation() = default;

// Pinned particles hold still; a motion's particles move at its velocity for the part of
// [t0, t0 + dt] inside its window (motions that overlap on a particle add up). Both have
// inverse mass 0 for the step, so the solver's x += dt v moves them exactly as scripted. A
// moving particle that is not pinned keeps its velocity when released.
void Simulation::stage_kinematics(double t0, double dt) {
  if (!model_.motions.empty()) {
    for (const Model::Motion& m : model_.motions)
      for (std::int32_t p : m.particles) driven_[p] = 0;
    for (const Model::Motion& m : model_.motions) {
      const double overlap = std::min(t0 + dt, m.end) - std::max(t0, m.start);
      if (overlap <= 0.0) continue;
      const Vec3 v = m.velocity * (overlap / dt);
      // A turn: the velocity that lands each particle exactly on its rotated position (a
      // chord, not the tangent, so the radius does not creep outwards).
      const double w = m.angular_velocity.norm();
      const Eigen::Matrix3d turn =
          w > 0.0 ? Eigen::AngleAxisd(w * overlap, m.angular_velocity / w).toRotationMatrix()
                  : Eigen::Matrix3d::Identity();
      const Vec3 pivot = m.pivot + m.velocity * (std::max(t0, m.start) - m.start);
      for (std::int32_t p : m.particles) {
        if (!driven_[p]) state_.vx[p] = state_.vy[p] = state_.vz[p] = 0.0;
        driven_[p] = 1;
        Vec3 u = v;
        if (w > 0.0) {
          const Vec3 x(state_.x[p], state_.y[p], state_.z[p]);
          u += (turn * (x - pivot) + pivot - x) / dt;
        }
        state_.vx[p] += u.x();
        state_.vy[p] += u.y();
        state_.vz[p] += u.z();
      }
    }
    for (const Model::Motion& m : model_.motions)
      for (std::int32_t p : m.particles)
        state_.inv_mass[p] = driven_[p] ? 0.0 : 1.0 / model_.mass[p];
  }
  for (std::int32_t p : model_.pinned) {
    if (!driven_[p]) state_.vx[p] = state_.vy[p] = state_.vz[p] = 0.0;
    state_.inv_mass[p] = 0.0;
  }
}

// Colliders, then the cloth against itself; where self-contact pushed cloth into a collider
// (a fold lying on the ground), a last collider pass wins: colliders are hard, cloth layers
// are corrected again at the next step.
void Simulation::stage_collide() {
  if (!colliders_->empty())
    colliders_->collide(state_, start_x_, start_y_, start_z_, settings_.collision.continuous,
                        context_->threads);
  if (!self_) return;
  self_->resolve(model_, state_, start_x_, start_y_, start_z_, context_->threads);
  if (!colliders_->empty())
    colliders_->collide_some(state_, start_x_, start_y_, start_z_, self_->touched());
}

void Simulation::stage_tear() {
  if (!settings_.tearing.enabled) return;
  if (!progressive_) {
    detail::tear_threshold(settings_.tearing, model_, context_->spring_length,
                           context_->spring_tension, state_);
    return;
  }
  progressive_->select(model_, state_, *splitter_, settings_.simulation.dt(), tear_slots_,
                       tear_loads_);
  if (!tear_slots_.empty()) apply_cuts(tear_slots_, tear_loads_);
}

// Cuts the slots, splits the mesh and re-bakes what the solver keeps per particle or element.
void Simulation::apply_cuts(const std::vector<std::int32_t>& slots,
                            const std::vector<double>& loads) {
  if (!splitter_->cut(model_, state_, slots, loads, state_.time, frame_ + 1, tears_)) return;
  context_->allocate(model_);
  solver_->prepare(model_, *context_);
  driven_.resize(model_.particle_count, 0);
  if (self_) self_->topology_changed(model_);
}

std::size_t Simulation::cut(const Vec3& from, const Vec3& to, bool at_rest) {
  if (!splitter_) splitter_ = std::make_unique<detail::Splitter>(model_);
  const std::vector<std::int32_t> slots = splitter_->path(model_, state_, from, to, at_rest);
  const std::size_t before = tears_.size();
  apply_cuts(slots, {});
  return tears_.size() - before;
}

void Simulation::grab(std::int32_t particle, const Vec3& target) {
  if (particle < 0 || std::size_t(particle) >= model_.particle_count)
    throw Error(ErrorKind::kInput, fmt::format("grab: no particle {}", particle));
  if (grabbed_ != particle) release();
  grabbed_ = particle;
  grab_target_ = target;
}

void Simulation::release() {
  // A released particle keeps its velocity (a throw); a pinned one stays where it was put.
  if (grabbed_ >= 0 && std::size_t(grabbed_) < model_.particle_count) {
    const auto p = std::size_t(grabbed_);
    if (!is_pinned(grabbed_) && !driven_[p]) state_.inv_mass[p] = 1.0 / model_.mass[p];
  }
  grabbed_ = -1;
}

bool Simulation::is_pinned(std::int32_t particle) const {
  return std::binary_search(model_.pinned.begin(), model_.pinned.end(), particle);
}

void Simulation::set_pinned(std::int32_t particle, bool pinned) {
  if (particle < 0 || std::size_t(particle) >= model_.particle_count)
    throw Error(ErrorKind::kInput, fmt::format("pin: no particle {}", particle));
  const auto at = std::lower_bound(model_.pinned.begin(), model_.pinned.end(), particle);
  const bool was = at != model_.pinned.end() && *at == particle;
  const auto p = std::size_t(particle);
  if (pinned && !was) {
    model_.pinned.insert(at, particle);
    state_.inv_mass[p] = 0.0;
    state_.vx[p] = state_.vy[p] = state_.vz[p] = 0.0;
  } else if (!pinned && was) {
    model_.pinned.erase(at);
    if (!driven_[p]) state_.inv_mass[p] = 1.0 / model_.mass[p];
  }
}

void Simulation::move(const std::vector<std::int32_t>& particles, const Vec3& velocity,
                      double duration) {
  for (std::int32_t p : particles)
    if (p < 0 || std::size_t(p) >= model_.particle_count)
      throw Error(ErrorKind::kInput, fmt::format("move: no particle {}", p));
  // Motions over for a whole step have released their particles: drop them.
  const double dt = settings_.simulation.dt();
  std::erase_if(model_.motions, [&](const Model::Motion& m) { return m.end <= state_.time - dt; });
  model_.motions.push_back({particles, velocity, state_.time, state_.time + duration});
}

bool Simulation::continue_from(const Simulation& other) {
  if (other.model_.particle_count != model_.particle_count ||
      other.model_.triangles.size() != model_.triangles.size())
    return false;
  for (auto [to, from] : {std::pair{&state_.x, &other.state_.x},
                          {&state_.y, &other.state_.y},
                          {&state_.z, &other.state_.z},
                          {&state_.vx, &other.state_.vx},
                          {&state_.vy, &other.state_.vy},
                          {&state_.vz, &other.state_.vz}})
    *to = *from;
  if (other.state_.broken.size() == state_.broken.size())  // threshold tearing's broken springs
    for (std::size_t e = 0; e < state_.broken.size(); ++e)
      if (other.state_.broken[e] && !state_.broken[e]) {
        state_.broken[e] = 1;
        state_.stiffness[e] = state_.damping[e] = 0.0;
        ++state_.broken_count;
      }
  for (std::int32_t p : model_.pinned) state_.inv_mass[std::size_t(p)] = 1.0 / model_.mass[p];
  model_.pinned = other.model_.pinned;
  for (std::int32_t p : model_.pinned) state_.inv_mass[std::size_t(p)] = 0.0;
  steps_ = std::llround(other.state_.time / dt());
  state_.time = double(steps_) * dt();
  frame_ = other.frame_;
  return true;
}

std::int32_t Simulation::pick(const Vec3& origin, const Vec3& dir, Vec3* hit) const {
  // Moller & Trumbore 1997: ray against each intact triangle, the nearest hit wins.
  double best = 1e300;
  std::int32_t nearest = -1;
  const State& s = state_;
  const auto at = [&s](std::int32_t i) {
    return Vec3(s.x[std::size_t(i)], s.y[std::size_t(i)], s.z[std::size_t(i)]);
  };
  for (std::size_t t = 0; t < model_.triangles.size() / 3; ++t) {
    bool intact = true;
    for (int e = 0; e < 3; ++e) {
      const std::int32_t spring = model_.triangle_springs[3 * t + std::size_t(e)];
      intact = intact && !(spring >= 0 && s.broken[std::size_t(spring)]);
    }
    if (!intact) continue;
    const std::int32_t* v = &model_.triangles[3 * t];
    const Vec3 a = at(v[0]), e1 = at(v[1]) - a, e2 = at(v[2]) - a;
    const Vec3 p = dir.cross(e2);
    const double det = e1.dot(p);
    if (std::abs(det) < 1e-18) continue;
    const Vec3 q = origin - a;
    const double u = q.dot(p) / det;
    if (u < 0.0 || u > 1.0) continue;
    const Vec3 r = q.cross(e1);
    const double w = dir.dot(r) / det;
    if (w < 0.0 || u + w > 1.0) continue;
    const double dist = e2.dot(r) / det;
    if (dist <= 0.0 || dist >= best) continue;
    best = dist;
    const double bary[3] = {1.0 - u - w, u, w};
    nearest = v[std::max_element(bary, bary + 3) - bary];
  }
  if (hit && nearest >= 0) *hit = origin + best * dir;
  return nearest;
}

void Simulation::step() {
  const double dt = settings_.simulation.dt();
  while (next_cut_ < settings_.cuts.size() &&
         settings_.cuts[next_cut_].time <= state_.time + 0.5 * dt) {
    const CutSettings& c = settings_.cuts[next_cut_++];
    cut(c.from, c.to, true);
  }
  stage_kinematics(state_.time, dt);
  if (grabbed_ >= 0 && std::size_t(grabbed_) < model_.particle_count) {
    // The grabbed particle is held kinematically and closes on the target as x' = (target -
    // x) / tau (a critically damped follow with time constant tau, at most kGrabSpeed), so
    // that it carries the cloth with no sag and is stable with every solver at any step.
    const auto p = std::size_t(grabbed_);
    const Vec3 x(state_.x[p], state_.y[p], state_.z[p]);
    Vec3 v = (grab_target_ - x) / std::max(kGrabTime, dt);
    if (v.norm() > kGrabSpeed) v *= kGrabSpeed / v.norm();
    state_.vx[p] = v.x(), state_.vy[p] = v.y(), state_.vz[p] = v.z();
    state_.inv_mass[p] = 0.0;
  }
  colliders_->begin_step(state_.time, double(steps_ + 1) * dt);
  start_x_ = state_.x, start_y_ = state_.y, start_z_ = state_.z;  // same size: no allocation
  solver_->advance(model_, state_, *context_);
  stage_collide();
  ++steps_;
  state_.time = double(steps_) * dt;  // a product, not a running sum: no drift over long runs
  stage_tear();
}

void Simulation::advance_frame() {
  const auto begin = std::chrono::steady_clock::now();
  context_->solver_iterations = 0;
  for (int i = 0; i < settings_.simulation.substeps; ++i) step();
  ++frame_;
  last_frame_ms_ =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - begin).count();
  check_blow_up();
}

void Simulation::check_blow_up() const {
  const auto fail = [this](const std::string& what) {
    throw Error(ErrorKind::kBlowUp,
                fmt::format("{}: the simulation blew up at frame {} (t = {:.4g} s): {}. Try a "
                            "smaller time step: more substeps (now {}, e.g. --set "
                            "simulation.substeps={}), softer springs or more damping.",
                            settings_.source, frame_, state_.time, what,
                            settings_.simulation.substeps, 2 * settings_.simulation.substeps));
  };
  for (std::size_t i = 0; i < model_.particle_count; ++i) {
    if (!std::isfinite(state_.x[i] + state_.y[i] + state_.z[i] + state_.vx[i] + state_.vy[i] +
                       state_.vz[i]))
      fail(fmt::format("particle {} has a non-finite position or velocity", i));
  }
  const FrameStats s = compute_stats(false);  // the energies and strain, not the pairs
  if (!std::isfinite(s.total)) fail("the energy is not finite");
  if (s.kinetic > energy_limit_)
    fail(fmt::format("kinetic energy {:.3g} J is beyond what the scene can supply ({:.3g} J)",
                     s.kinetic, energy_limit_));
  if (s.max_strain > 10.0)
    fail(fmt::format("a spring is stretched to {:.3g} times its rest length", 1.0 + s.max_strain));
}

namespace {

// Sum of 1/2 k (theta - theta0)^2 over the hinges.
double bending_energy(const Hinges& h, const State& s) {
  double sum = 0.0;
  Vec3 grad[4];
  for (std::size_t k = 0; k < h.size(); ++k) {
    auto at = [&s](std::int32_t i) { return Vec3(s.x[i], s.y[i], s.z[i]); };
    double theta = 0.0;
    if (detail::dihedral(at(h.a[k]), at(h.b[k]), at(h.c[k]), at(h.d[k]), theta, grad))
      sum += 0.5 * h.stiffness[k] * (theta - h.rest_angle[k]) * (theta - h.rest_angle[k]);
  }
  return sum;
}

// Sum of 1/2 k |r|^2 over the angle springs.
double angle_energy(const AngleSprings& as, const State& s) {
  double sum = 0.0;
  for (std::size_t k = 0; k < as.size(); ++k) {
    auto at = [&s](std::int32_t i) { return Vec3(s.x[i], s.y[i], s.z[i]); };
    Vec3 r;
    Eigen::Matrix3d p1, p2;
    if (detail::angle_spring(at(as.a[k]), at(as.b[k]), at(as.c[k]), r, p1, p2))
      sum += 0.5 * as.stiffness[k] * r.squaredNorm();
  }
  return sum;
}

}  // namespace

FrameStats Simulation::stats() const {
  return compute_stats(true);
}

FrameStats Simulation::compute_stats(bool intersections) const {
  FrameStats f;
  f.frame = frame_;
  f.time = state_.time;
  const Vec3& g = settings_.simulation.gravity;
  for (std::size_t i = 0; i < model_.particle_count; ++i) {
    const double m = model_.mass[i];
    const double v2 =
        state_.vx[i] * state_.vx[i] + state_.vy[i] * state_.vy[i] + state_.vz[i] * state_.vz[i];
    f.kinetic += 0.5 * m * v2;
    f.potential -= m * (g.x() * state_.x[i] + g.y() * state_.y[i] + g.z() * state_.z[i]);
  }
  const Springs& sp = model_.springs;
  for (std::size_t e = 0; e < sp.size(); ++e) {
    if (state_.broken[e]) continue;
    const std::int32_t a = sp.a[e], b = sp.b[e];
    const double dx = state_.x[a] - state_.x[b], dy = state_.y[a] - state_.y[b],
                 dz = state_.z[a] - state_.z[b];
    const double stretch = std::sqrt(dx * dx + dy * dy + dz * dz) - sp.rest[e];
    // An inextensible (infinitely stiff) constraint stores no elastic energy it could release.
    if (std::isfinite(state_.stiffness[e]))
      f.elastic += 0.5 * state_.stiffness[e] * stretch * stretch;
    if (sp.kind[e] == SpringKind::kStructural)
      f.max_strain = std::max(f.max_strain, stretch / sp.rest[e]);
  }
  f.elastic += bending_energy(model_.hinges, state_) + angle_energy(model_.angles, state_);
  f.total = f.kinetic + f.potential + f.elastic;
  f.broken_springs = state_.broken_count;
  std::vector<std::int32_t> piece;
  f.pieces = detail::count_pieces(model_, state_, piece);
  f.collider_penetrations = count_penetrations();
  if (intersections) f.self_intersections = detail::count_self_intersections(model_, state_);
  f.step_ms = last_frame_ms_;
  f.solver_iterations = context_->solver_iterations;
  f.solver_residual = context_->solver_residual;
  return f;
}

std::size_t Simulation::count_penetrations() const {
  return colliders_->count_penetrations(state_);
}

Vec3 Simulation::pin_reaction() const {
  // A held particle's total force (springs, gravity, drag) is what the holder must cancel:
  // the reaction on the cloth is its opposite.
  Vec3 r = Vec3::Zero();
  if (!context_->have_forces) solver_->evaluate_forces(model_, state_, *context_);
  for (std::size_t i = 0; i < model_.particle_count; ++i)
    if (state_.inv_mass[i] == 0.0) r -= Vec3(context_->fx[i], context_->fy[i], context_->fz[i]);
  return r;
}

}  // namespace drape
