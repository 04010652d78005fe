#include "calibration/scalar_regressors.hpp"

namespace calstand::calibration {

Eigen::Matrix<double, 1, 9> scalar_regressor_row(const Eigen::Vector3d& x_unit) {
  const double x = x_unit.x(), y = x_unit.y(), z = x_unit.z();
  Eigen::Matrix<double, 1, 9> row;
  row << x, y, z, x * x, y * y, z * z, x * y, x * z, y * z;
  return row;
}

double scalar_observation(const Eigen::Vector3d& y, double reference_norm) {
  return 0.5 * (y.squaredNorm() / (reference_norm * reference_norm) - 1.0);
}

}  // namespace calstand::calibration
