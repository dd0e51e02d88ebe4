// The report's tearing rule: a spring breaks for good when its elastic tension passes max_force
// (N) or its strain passes max_strain (compression never tears). A broken spring keeps its slot
// with k = c = 0.
#pragma once

#include <drape/model.h>
#include <drape/settings.h>
#include <drape/state.h>

#include <vector>

namespace drape::detail {

// Uses the spring lengths and tensions of the last force evaluation. Returns the springs broken
// now.
std::size_t tear_threshold(const TearingSettings& t, const Model& m,
                           const std::vector<double>& length, const std::vector<double>& tension,
                           State& s);

}  // namespace drape::detail
