#include "collision/sphere_fit.h"

#include <Eigen/Dense>
#include <cmath>

namespace drape::detail {

bool fit_sphere(const std::vector<Vec3>& points, SphereFit& fit) {
  const Eigen::Index n = Eigen::Index(points.size());
  if (n < 4) return false;
  Eigen::MatrixXd a(n, 4);
  Eigen::VectorXd b(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const Vec3& p = points[std::size_t(i)];
    a.row(i) << 2.0 * p.x(), 2.0 * p.y(), 2.0 * p.z(), 1.0;
    b[i] = p.squaredNorm();
  }
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(a);
  if (qr.rank() < 4) return false;
  const Eigen::Vector4d s = qr.solve(b);
  fit.center = s.head<3>();
  const double r2 = s[3] + fit.center.squaredNorm();
  if (!(r2 > 0.0)) return false;
  fit.radius = std::sqrt(r2);
  double sum = 0.0;
  for (const Vec3& p : points) sum += std::pow((p - fit.center).norm() - fit.radius, 2);
  fit.rms_error = std::sqrt(sum / double(n));
  return true;
}

}  // namespace drape::detail
