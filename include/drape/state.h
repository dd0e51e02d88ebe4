// The state: hot, per-particle data that a step changes, as structure of arrays.
#pragma once

#include <drape/model.h>

#include <cstdint>
#include <vector>

namespace drape {

struct State {
  std::vector<double> x, y, z;       // m
  std::vector<double> vx, vy, vz;    // m/s
  std::vector<double> inv_mass;      // 1/kg, 0 for particles held kinematically this step
  std::vector<std::uint8_t> broken;  // per spring: 1 once torn (its k and c are then 0)
  std::vector<double> stiffness;     // per spring, N/m: the model's, or 0 once broken
  std::vector<double> damping;       // per spring, N*s/m: the model's, or 0 once broken
  std::size_t broken_count = 0;
  double time = 0.0;  // s

  static State from_model(const Model& model);
};

}  // namespace drape
