// `substeps = "auto"`: the steps per frame each solver takes when the scene leaves them to it.
// One function per rule; each solver's entry in the list (solvers/registry.cpp) names its own.
#pragma once

#include <drape/model.h>
#include <drape/settings.h>

namespace drape {

// Steps per frame for settings.simulation.solver on this model: its entry's rule.
int choose_substeps(const Settings& settings, const Model& model);

// The rules (step_choice.cpp): a stability bound for the explicit integrators, an accuracy rule
// for xpbd and the backward Euler solvers.
int explicit_substeps(const Settings& settings, const Model& model);
int forward_euler_substeps(const Settings& settings, const Model& model);
int xpbd_substeps(const Settings& settings, const Model& model);
int implicit_substeps(const Settings& settings, const Model& model);
int projective_substeps(const Settings& settings, const Model& model);

}  // namespace drape
