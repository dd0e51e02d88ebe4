// Fitting a sphere to points (the report read its sphere's centre and radius off an OBJ).
#pragma once

#include <drape/settings.h>

#include <vector>

namespace drape::detail {

struct SphereFit {
  Vec3 center;
  double radius;
  double rms_error;  // m, RMS of |p - c| - r over the points
};

// Linear least squares on |p|^2 = 2 c.p + (r^2 - |c|^2), solved with Eigen's QR. Returns false
// when the points do not determine a sphere (fewer than 4, or all on a plane).
bool fit_sphere(const std::vector<Vec3>& points, SphereFit& fit);

}  // namespace drape::detail
