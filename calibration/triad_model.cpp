#include "calibration/triad_model.hpp"

#include <Eigen/LU>

namespace calstand::calibration {

Eigen::Vector3d TriadModel::measure(const Eigen::Vector3d& x) const {
  return (Eigen::Matrix3d::Identity() + M) * x + B;
}

Eigen::Vector3d TriadModel::compensate(const Eigen::Vector3d& y) const {
  return (Eigen::Matrix3d::Identity() + M).partialPivLu().solve(y - B);
}

Eigen::Vector3d TriadModel::nonorthogonality() const {
  return {M(0, 1) + M(1, 0), M(0, 2) + M(2, 0), M(1, 2) + M(2, 1)};
}

Vector9d TriadModel::scalar_parameters() const {
  Vector9d theta;
  theta << B, M.diagonal(), nonorthogonality();
  return theta;
}

TriadModel TriadModel::from_scalar_parameters(const Vector9d& theta) {
  TriadModel t;
  t.B = theta.segment<3>(0);
  t.M.diagonal() = theta.segment<3>(3);
  t.set_nonorthogonality(theta.segment<3>(6));
  return t;
}

void TriadModel::set_nonorthogonality(const Eigen::Vector3d& pairs) {
  M(0, 1) = M(1, 0) = pairs[0] / 2;
  M(0, 2) = M(2, 0) = pairs[1] / 2;
  M(1, 2) = M(2, 1) = pairs[2] / 2;
}

}  // namespace calstand::calibration
