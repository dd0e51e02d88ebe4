// Interaction, the library calls the viewer makes: cut, grab and release, pin and unpin, move,
// continue from another run, pick; and gravity changed during a run (the lab's slow loading). A
// kinematic edit (pin, move) re-bakes the model and the solver (Simulation::rebake), so that it
// acts as the same edit written in the scene would.
#include <drape/error.h>
#include <drape/simulation.h>

#include "solvers/solver.h"
#include "tearing/split.h"

#include <fmt/format.h>
#include <algorithm>
#include <cmath>

namespace drape {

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
  if (kinematics_.grabbed != particle) release();
  kinematics_.grabbed = particle;
  kinematics_.grab_target = target;
}

void Simulation::release() {
  // A released particle keeps its velocity (a throw); a pinned one stays where it was put.
  const std::int32_t g = kinematics_.grabbed;
  if (g >= 0 && std::size_t(g) < model_.particle_count) {
    const auto p = std::size_t(g);
    if (!is_pinned(g) && !driven_[p]) state_.inv_mass[p] = 1.0 / model_.mass[p];
  }
  kinematics_.grabbed = -1;
}

void Simulation::set_gravity(const Vec3& gravity) {
  if (!gravity.allFinite())
    throw Error(ErrorKind::kInput, "set_gravity: the gravity must be finite");
  resolved_.gravity = gravity;
  context_->in.gravity = gravity;
}

bool Simulation::is_pinned(std::int32_t particle) const {
  return kinematics_.is_pinned(particle);
}

void Simulation::set_pinned(std::int32_t particle, bool pinned) {
  if (particle < 0 || std::size_t(particle) >= model_.particle_count)
    throw Error(ErrorKind::kInput, fmt::format("pin: no particle {}", particle));
  std::vector<std::int32_t>& pins = kinematics_.pinned;
  const auto at = std::lower_bound(pins.begin(), pins.end(), particle);
  const bool was = at != pins.end() && *at == particle;
  if (pinned == was) return;
  const std::vector<std::int32_t> before = pins;
  const auto p = std::size_t(particle);
  if (pinned) {
    pins.insert(at, particle);
    state_.inv_mass[p] = 0.0;
    state_.vx[p] = state_.vy[p] = state_.vz[p] = 0.0;
  } else {
    pins.erase(at);
    if (!driven_[p]) state_.inv_mass[p] = 1.0 / model_.mass[p];
  }
  rebake(before, false);
}

void Simulation::move(const std::vector<std::int32_t>& particles, const Vec3& velocity,
                      double duration) {
  for (std::int32_t p : particles)
    if (p < 0 || std::size_t(p) >= model_.particle_count)
      throw Error(ErrorKind::kInput, fmt::format("move: no particle {}", p));
  // Motions over for a whole step have released their particles: drop them.
  std::vector<Motion>& motions = kinematics_.motions;
  std::erase_if(motions, [&](const Motion& m) { return m.end <= state_.time - dt(); });
  motions.push_back({particles, velocity, state_.time, state_.time + duration});
  rebake(kinematics_.pinned, false);  // the tethers' anchors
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
  const std::vector<std::int32_t> before = kinematics_.pinned;
  for (std::int32_t p : before) state_.inv_mass[std::size_t(p)] = 1.0 / model_.mass[p];
  kinematics_.pinned = other.kinematics_.pinned;
  for (std::int32_t p : kinematics_.pinned) state_.inv_mass[std::size_t(p)] = 0.0;
  rebake(before, false);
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

}  // namespace drape
