// The reactions: the force each pin set, motion and collider exerts on the cloth over a frame
// (reactions.csv). Per particle, Newton's second law leaves r = m a - f for what the model's
// forces f (gravity, drag, springs, bending) do not supply; r is summed over the particles each
// holder holds or touches.
#include <drape/simulation.h>

#include "collision/collider.h"
#include "solvers/solver.h"

#include <fmt/format.h>

namespace drape {

std::vector<std::string> Simulation::reaction_names() const {
  std::vector<std::string> names;
  for (std::size_t k = 0; k < settings_.pins.size(); ++k) names.push_back(fmt::format("pin{}", k));
  for (std::size_t k = 0; k < settings_.motions.size(); ++k)
    names.push_back(fmt::format("motion{}", k));
  for (std::size_t c = 0; c < settings_.colliders.size(); ++c)
    names.push_back(fmt::format("{}{}", detail::shape_entry(settings_.colliders[c].type).name, c));
  names.push_back("held");
  names.push_back("free");
  return names;
}

Reactions Simulation::reactions() const {
  Reactions out;
  out.names = reaction_names();
  out.force.assign(out.names.size(), Vec3::Zero());
  const std::size_t holders = settings_.pins.size() + settings_.motions.size();
  const std::size_t held_other = out.names.size() - 2, free = out.names.size() - 1;
  if (!context_->have_forces) solver_->evaluate_forces(model_, state_, *context_);
  // The frame's mean acceleration; none before the first frame (or for a tear's new copies).
  const bool inertia = frame_seconds_ > 0.0 && frame_vx_.size() == model_.particle_count;
  for (std::size_t i = 0; i < model_.particle_count; ++i) {
    Vec3 r = -Vec3(context_->fx[i], context_->fy[i], context_->fz[i]);
    if (inertia)
      r += model_.mass[i] / frame_seconds_ *
           Vec3(state_.vx[i] - frame_vx_[i], state_.vy[i] - frame_vy_[i],
                state_.vz[i] - frame_vz_[i]);
    std::size_t slot = free;
    if (state_.inv_mass[i] == 0.0) {
      const bool known = i < holder_.size() && holder_[i] >= 0;
      slot = known ? std::size_t(holder_[i]) : held_other;
    } else {
      // Touching: within a micrometre (plus a thousandth of the thickness) of the offset
      // surface, where the collision stage and the solvers' contacts leave a particle.
      double nearest = std::numeric_limits<double>::infinity();
      for (std::size_t c = 0; c < colliders_->size(); ++c) {
        if (colliders_->point_clear(c, state_.x[i], state_.y[i], state_.z[i])) continue;
        const double phi = colliders_->query(c, Vec3(state_.x[i], state_.y[i], state_.z[i])).phi;
        const double tol = 1e-6 + 1e-3 * (*colliders_)[c].settings().thickness;
        if (phi < tol && phi < nearest) nearest = phi, slot = holders + c;
      }
    }
    // Before the first frame the acceleration is unknown; a free particle that touches nothing
    // then counts as unforced (as in free fall) rather than as its unbalanced weight.
    if (slot == free && !inertia) continue;
    out.force[slot] += r;
  }
  return out;
}

}  // namespace drape
