// What a run reports and checks about its state: the frame's statistics (stats.csv), the pin
// reaction, the penetration count, and the blow-up check after each frame.
#include <drape/error.h>
#include <drape/simulation.h>

#include "collision/collider.h"
#include "collision/self.h"
#include "model/angle_spring.h"
#include "model/dihedral.h"
#include "sim/checks.h"
#include "solvers/solver.h"
#include "tearing/split.h"

#include <fmt/format.h>
#include <algorithm>
#include <cmath>

namespace drape {

namespace detail {

double blow_up_energy(const Settings& settings, const Model& model, const Kinematics& kinematics,
                      double hand_speed) {
  double extent = 0.0;
  for (std::size_t i = 0; i < model.particle_count; ++i)
    extent = std::max(
        {extent, std::abs(model.rest_x[i]), std::abs(model.rest_y[i]), std::abs(model.rest_z[i])});
  // The fastest a rigid motion moves a point within the scene's extent.
  const auto rigid_speed = [extent](const Vec3& velocity, const Vec3& angular) {
    return velocity.norm() + angular.norm() * (2.0 * extent + 1.0);
  };
  double fastest = settings.cloth.velocity.norm();
  for (const Motion& m : kinematics.motions)
    fastest = std::max(fastest, rigid_speed(m.velocity, m.angular_velocity));
  for (const ColliderSettings& c : settings.colliders) {  // a moving collider can fling cloth
    const ColliderMotion& m = c.motion;
    fastest = std::max(fastest, 2.0 * rigid_speed(m.velocity, m.angular_velocity));
    for (std::size_t k = 1; k < m.keyframes.size(); ++k)
      fastest = std::max(fastest, 2.0 * (m.keyframes[k].offset - m.keyframes[k - 1].offset).norm() /
                                      (m.keyframes[k].time - m.keyframes[k - 1].time));
  }
  const double g = settings.simulation.gravity.norm();
  fastest = std::max(fastest, hand_speed);
  return 1e3 * model.total_mass * (g * (2.0 * extent + 10.0) + fastest * fastest + 1.0);
}

}  // namespace detail

void Simulation::check_blow_up() const {
  const auto fail = [this](const std::string& what) {
    throw Error(ErrorKind::kBlowUp,
                fmt::format("{}: the simulation blew up at frame {} (t = {:.4g} s): {}. Try a "
                            "smaller time step: more substeps (now {}, e.g. --set "
                            "simulation.substeps={}), softer springs or more damping.",
                            settings_.source, frame_, state_.time, what, resolved_.substeps,
                            2 * resolved_.substeps));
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
  const Vec3& g = resolved_.gravity;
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
  f.solver_iterations = context_->report.solver_iterations;
  f.solver_residual = context_->report.solver_residual;
  f.solver_converged = context_->report.solver_converged;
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
