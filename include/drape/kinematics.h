// Kinematic control: which particles are held still (pins), driven along a scripted path
// (motions) or held by the viewer's hand (the grab). A run-time record owned by the simulation,
// not part of the model: built from the scene's [[pin]] and [[motion]] tables, changed during a
// run by Simulation::set_pinned, move and grab, and carried over to the copies of a particle
// that a tear splits. Kinematic particles have inverse mass 0 for the step.
#pragma once

#include <drape/settings.h>

#include <cstdint>
#include <vector>

namespace drape {

struct Model;

// Particles moved at a velocity and turned about a pivot over [start, end).
struct Motion {
  std::vector<std::int32_t> particles;
  Vec3 velocity;                         // m/s
  double start, end;                     // s
  Vec3 angular_velocity = Vec3::Zero();  // rad/s, about `pivot` (+ velocity * (t - start))
  Vec3 pivot = Vec3::Zero();             // m
};

struct Kinematics {
  std::vector<std::int32_t> pinned;  // particles held still, sorted, unique
  std::vector<Motion> motions;       // in the scene's order, then those added by `move`
  std::int32_t grabbed = -1;         // the particle the viewer's hand holds, or -1
  Vec3 grab_target = Vec3::Zero();   // m, where the hand pulls it

  bool is_pinned(std::int32_t particle) const;
  // Every particle that is pinned or in a motion, sorted, unique (the tethers' anchors).
  std::vector<std::int32_t> anchors() const;
  // Particle `copy` (numbered after every other) was split from `from` by a tear: it is
  // pinned if `from` is and joins `from`'s motions.
  void add_copy(std::int32_t from, std::int32_t copy);
};

// The scene's pins and motions resolved on the model's particles; throws Error(kInput) for a
// selector that selects nothing.
Kinematics build_kinematics(const Settings& settings, const Model& model);

}  // namespace drape
