#include "tearing/threshold.h"

#include <cmath>

namespace drape::detail {

std::size_t tear_threshold(const TearingSettings& t, const Model& m,
                           const std::vector<double>& length, const std::vector<double>& tension,
                           State& s) {
  const double max_force = t.max_force > 0.0 ? t.max_force : INFINITY;
  const double max_strain = t.max_strain > 0.0 ? t.max_strain : INFINITY;
  std::size_t broken = 0;
  for (std::size_t e = 0; e < m.springs.size(); ++e) {
    if (s.broken[e]) continue;
    const double stretch = length[e] - m.springs.rest[e];
    const double force = tension[e];  // tension only: cloth does not tear in compression
    if (force > max_force || stretch > max_strain * m.springs.rest[e]) {
      s.broken[e] = 1;
      s.stiffness[e] = 0.0;
      s.damping[e] = 0.0;
      ++broken;
    }
  }
  s.broken_count += broken;
  return broken;
}

}  // namespace drape::detail
