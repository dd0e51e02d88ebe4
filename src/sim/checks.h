// Run-time checks: the energy beyond which a run has blown up.
#pragma once

#include <drape/kinematics.h>
#include <drape/model.h>
#include <drape/settings.h>

namespace drape::detail {

// A blow-up is kinetic energy far beyond anything the scene can supply (J): the work gravity
// can do over the sheet's extent plus a few metres, and the kinetic energy of the fastest
// scripted motion, moving collider, initial velocity or the viewer's hand (`hand_speed`, m/s).
double blow_up_energy(const Settings& settings, const Model& model, const Kinematics& kinematics,
                      double hand_speed);

}  // namespace drape::detail
