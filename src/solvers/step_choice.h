// `substeps = "auto"`: the steps per frame each solver takes when the scene leaves them to it.
#pragma once

#include <drape/model.h>
#include <drape/settings.h>

namespace drape {

// Steps per frame for settings.simulation.solver on this model: a stability bound for the
// explicit integrators, an accuracy rule for xpbd and implicit-euler (step_choice.cpp).
int choose_substeps(const Settings& settings, const Model& model);

}  // namespace drape
