#include "calibration/scale_model.hpp"

#include <Eigen/Eigenvalues>

namespace calstand::calibration {

Eigen::Matrix3d symmetric_factor(const Vector9d& t) {
  Eigen::Matrix3d P;
  P << 1.0 + t(3), 0.5 * t(6), 0.5 * t(7),  //
      0.5 * t(6), 1.0 + t(4), 0.5 * t(8),   //
      0.5 * t(7), 0.5 * t(8), 1.0 + t(5);
  return P;
}

Vector9d theta_from_symmetric(const Eigen::Matrix3d& P, const Eigen::Vector3d& B) {
  Vector9d t;
  t << B, P(0, 0) - 1.0, P(1, 1) - 1.0, P(2, 2) - 1.0, P(0, 1) + P(1, 0), P(0, 2) + P(2, 0),
      P(1, 2) + P(2, 1);
  return t;
}

Eigen::Matrix3d left_polar_symmetric(const Eigen::Matrix3d& F) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(F * F.transpose());
  return es.eigenvectors() * es.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal() *
         es.eigenvectors().transpose();
}

Vector9d scalar_parameters_of(const Eigen::Matrix3d& M, const Eigen::Vector3d& B) {
  return theta_from_symmetric(left_polar_symmetric(Eigen::Matrix3d::Identity() + M), B);
}

}  // namespace calstand::calibration
