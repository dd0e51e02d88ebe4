// The step, as a table of contents: scripted cuts -> kinematics (pins, motions, the grab) ->
// solve (forces and integration) -> collide -> clock -> tear. The set-up is named the same way:
// the model and the kinematics from the settings, the step context's inputs, the solver with its
// knobs, the colliders, the initial velocities, tearing. Interaction (interaction.cpp) and the
// statistics and run-time checks (stats.cpp) are beside it.
#include <drape/error.h>
#include <drape/simulation.h>

#include "collision/collider.h"
#include "collision/self.h"
#include "sim/checks.h"
#include "sim/thread_choice.h"
#include "solvers/solver.h"
#include "solvers/step_choice.h"
#include "tearing/progressive.h"
#include "tearing/split.h"
#include "tearing/threshold.h"

#include <omp.h>

#include <fmt/format.h>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

namespace drape {

int substeps_for_grid(const Settings& scene, int n) {
  if (!scene.cloth.is_grid() || scene.simulation.auto_substeps()) return scene.simulation.substeps;
  const int base = std::max(scene.cloth.nu, scene.cloth.nv) - 1;
  return std::max(1, int(std::ceil(scene.simulation.substeps * double(n - 1) / double(base))));
}

int SimulationSettings::frame_count() const {
  // In double until clamped: duration x fps can pass int's range (the scene loader refuses
  // more than kMaxFrames, scene/scene_sections.h, naming the key).
  return int(
      std::clamp(std::round(duration * double(fps)), 1.0, double(std::numeric_limits<int>::max())));
}

namespace {

// What the run resolves from the settings and its model: the substeps of "auto", the time step,
// the thread count, the cuts in time order.
ResolvedSettings resolve(const Settings& s, const Model& model) {
  ResolvedSettings r;
  r.substeps = s.simulation.auto_substeps() ? choose_substeps(s, model) : s.simulation.substeps;
  r.dt = 1.0 / (double(s.simulation.fps) * double(r.substeps));
  r.gravity = s.simulation.gravity;
  r.threads = s.simulation.threads > 0 ? s.simulation.threads : omp_get_max_threads();
  r.cuts = s.cuts;
  std::stable_sort(r.cuts.begin(), r.cuts.end(),
                   [](const CutSettings& a, const CutSettings& b) { return a.time < b.time; });
  return r;
}

// The step context's inputs that hold for the whole run (the thread count is set per step).
std::unique_ptr<StepContext> make_context(const Settings& s, const ResolvedSettings& r) {
  auto ctx = std::make_unique<StepContext>();
  ctx->in.dt = r.dt;
  ctx->in.gravity = r.gravity;
  ctx->in.drag = s.material.drag;
  ctx->in.threads = r.threads;
  ctx->in.need_spring_lengths = s.tearing.enabled && s.tearing.model == TearingModel::kThreshold;
  return ctx;
}

}  // namespace

Simulation::Simulation(Settings settings)
    : settings_(std::move(settings)),
      model_(build_model(settings_, &kinematics_)),
      resolved_(resolve(settings_, model_)),
      state_(State::from_model(model_)),
      solver_(make_solver(settings_.simulation.solver, SolverOptions::from(settings_.simulation))),
      context_(make_context(settings_, resolved_)),
      thread_choice_(std::make_unique<detail::ThreadChoice>()),
      colliders_(std::make_unique<detail::ColliderSet>(settings_.colliders, settings_.base_dir,
                                                       settings_.source)) {
  context_->allocate(model_);
  context_->in.colliders = colliders_.get();
  if (settings_.collision.self)
    self_ = std::make_unique<detail::SelfCollision>(model_, settings_.collision);
  solver_->prepare(model_, kinematics_, *context_);
  driven_.assign(model_.particle_count, 0);
  baked_particles_ = model_.particle_count;
  init_velocities();
  init_tearing();
  init_holders();
  energy_limit_ = detail::blow_up_energy(settings_, model_, kinematics_, kGrabSpeed);
}

Simulation::~Simulation() = default;

// Kinematic particles start still with inverse mass 0; the others at the cloth's velocity.
void Simulation::init_velocities() {
  for (std::int32_t p : kinematics_.pinned) state_.inv_mass[p] = 0.0;
  const Vec3& v0 = settings_.cloth.velocity;
  for (std::size_t i = 0; i < model_.particle_count; ++i)
    if (state_.inv_mass[i] != 0.0)
      state_.vx[i] = v0.x(), state_.vy[i] = v0.y(), state_.vz[i] = v0.z();
}

// Which scene pin set or motion holds each particle, for reactions(): the first pin set that
// selects it, else its first motion.
void Simulation::init_holders() {
  holder_.assign(model_.particle_count, -1);
  for (std::size_t k = 0; k < settings_.pins.size(); ++k)
    for (const std::string& sel : settings_.pins[k].select)
      for (std::int32_t p : select_particles(model_, sel, settings_.source))
        if (holder_[p] < 0) holder_[p] = std::int32_t(k);
  const auto pins = std::int32_t(settings_.pins.size());
  for (std::size_t k = 0; k < kinematics_.motions.size(); ++k)
    for (std::int32_t p : kinematics_.motions[k].particles)
      if (std::size_t(p) < holder_.size() && holder_[p] < 0) holder_[p] = pins + std::int32_t(k);
}

// Progressive tearing and scripted cuts need the splitter; the cuts run in time order.
void Simulation::init_tearing() {
  const bool progressive =
      settings_.tearing.enabled && settings_.tearing.model == TearingModel::kProgressive;
  if (progressive || !settings_.cuts.empty())
    splitter_ = std::make_unique<detail::Splitter>(model_);
  if (progressive) progressive_ = std::make_unique<detail::ProgressiveTearing>(model_, settings_);
}

// One step on the thread count the step's ThreadChoice picks (sim/thread_choice.h): the
// same bits for any count, so only the time depends on it.
void Simulation::step() {
  const double t0 = state_.time, dt = resolved_.dt;
  const bool adapt = resolved_.threads > 1;
  if (adapt) context_->in.threads = thread_choice_->next(resolved_.threads);
  stage_scripted_cuts(t0, dt);
  stage_kinematics(t0, dt);
  stage_grab(dt);
  stage_solve(t0, dt);
  stage_collide();
  stage_clock(dt);
  stage_tear();
  if (adapt) thread_choice_->done();
}

// The scene's [[cut]]s due by the middle of this step.
void Simulation::stage_scripted_cuts(double t0, double dt) {
  while (next_cut_ < resolved_.cuts.size() && resolved_.cuts[next_cut_].time <= t0 + 0.5 * dt) {
    const CutSettings& c = resolved_.cuts[next_cut_++];
    cut(c.from, c.to, true);
  }
}

// Pinned particles hold still; a motion's particles move at its velocity for the part of
// [t0, t0 + dt] inside its window (motions that overlap on a particle add up). Both have
// inverse mass 0 for the step, so the solver's x += dt v moves them exactly as scripted. A
// moving particle that is not pinned keeps its velocity when released.
void Simulation::stage_kinematics(double t0, double dt) {
  if (!kinematics_.motions.empty()) {
    for (const Motion& m : kinematics_.motions)
      for (std::int32_t p : m.particles) driven_[p] = 0;
    for (const Motion& m : kinematics_.motions) {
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
    for (const Motion& m : kinematics_.motions)
      for (std::int32_t p : m.particles)
        state_.inv_mass[p] = driven_[p] ? 0.0 : 1.0 / model_.mass[p];
  }
  for (std::int32_t p : kinematics_.pinned) {
    if (!driven_[p]) state_.vx[p] = state_.vy[p] = state_.vz[p] = 0.0;
    state_.inv_mass[p] = 0.0;
  }
}

// The grabbed particle is held kinematically and closes on the target as x' = (target - x) /
// tau (a critically damped follow with time constant tau, at most kGrabSpeed), so that it
// carries the cloth with no sag and is stable with every solver at any step.
void Simulation::stage_grab(double dt) {
  const std::int32_t g = kinematics_.grabbed;
  if (g < 0 || std::size_t(g) >= model_.particle_count) return;
  const auto p = std::size_t(g);
  const Vec3 x(state_.x[p], state_.y[p], state_.z[p]);
  Vec3 v = (kinematics_.grab_target - x) / std::max(kGrabTime, dt);
  if (v.norm() > kGrabSpeed) v *= kGrabSpeed / v.norm();
  state_.vx[p] = v.x(), state_.vy[p] = v.y(), state_.vz[p] = v.z();
  state_.inv_mass[p] = 0.0;
}

// Forces and integration over [t0, t0 + dt], the colliders placed for the step.
void Simulation::stage_solve(double t0, double dt) {
  colliders_->begin_step(t0, double(steps_ + 1) * dt);
  start_x_ = state_.x, start_y_ = state_.y, start_z_ = state_.z;  // same size: no allocation
  solver_->advance(model_, state_, *context_);
}

void Simulation::stage_clock(double dt) {
  ++steps_;
  state_.time = double(steps_) * dt;  // a product, not a running sum: no drift over long runs
}

// Colliders, then the cloth against itself; where self-contact pushed cloth into a collider
// (a fold lying on the ground), a last collider pass wins: colliders are hard, cloth layers
// are corrected again at the next step.
void Simulation::stage_collide() {
  if (!colliders_->empty())
    colliders_->collide(state_, start_x_, start_y_, start_z_, settings_.collision.continuous,
                        context_->in.threads);
  if (!self_) return;
  self_->resolve(model_, state_, start_x_, start_y_, start_z_, context_->in.threads);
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
  progressive_->select(model_, state_, *splitter_, dt(), tear_slots_, tear_loads_);
  if (!tear_slots_.empty()) apply_cuts(tear_slots_, tear_loads_);
}

// Cuts the slots, splits the mesh and re-bakes what the solver keeps per particle or element.
void Simulation::apply_cuts(const std::vector<std::int32_t>& slots,
                            const std::vector<double>& loads) {
  if (!splitter_->cut(model_, state_, kinematics_, slots, loads, state_.time, frame_ + 1, tears_))
    return;
  cut_log_.push_back({slots, loads, state_.time, frame_ + 1});
  rebake(kinematics_.pinned, true);  // a split particle's copies are held as it was
}

void Simulation::rebake(const std::vector<std::int32_t>& held_before, bool topology) {
  rebake_clamps(model_, held_before, kinematics_.pinned);
  context_->allocate(model_);
  solver_->prepare(model_, kinematics_, *context_);
  driven_.resize(model_.particle_count, 0);
  if (topology && self_) self_->topology_changed(model_);
}

void Simulation::advance_frame() {
  const auto begin = std::chrono::steady_clock::now();
  frame_vx_ = state_.vx, frame_vy_ = state_.vy, frame_vz_ = state_.vz;  // no allocation after one
  const double t0 = state_.time;
  context_->report.solver_iterations = 0;
  context_->report.solver_converged = true;
  for (int i = 0; i < resolved_.substeps; ++i) step();
  ++frame_;
  frame_seconds_ = state_.time - t0;
  last_frame_ms_ =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - begin).count();
  check_blow_up();
}

}  // namespace drape
