#include "calibration/least_squares.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

namespace calstand::calibration {

DesignSvd::DesignSvd(const Eigen::MatrixXd& J) {
  const Eigen::Index p = J.cols();
  // The lower triangle, one dot product of two (contiguous) columns each: for n × 9 designs
  // Eigen's rank update packs J for its blocked kernel first, 20× the instructions.
  Eigen::MatrixXd gram(p, p);
  for (Eigen::Index j = 0; j < p; ++j)
    for (Eigen::Index i = j; i < p; ++i) gram(i, j) = J.col(i).dot(J.col(j));
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(gram);
  // Eigen sorts eigenvalues increasingly; singular values go largest first.
  s_ = es.eigenvalues().reverse().cwiseMax(0.0).cwiseSqrt();
  V_ = es.eigenvectors().rowwise().reverse();
}

Eigen::VectorXd DesignSvd::solve(const Eigen::MatrixXd& J, const Eigen::VectorXd& r,
                                 int rank) const {
  const int k = std::clamp(rank, 0, static_cast<int>(s_.size()));
  const Eigen::VectorXd c = V_.leftCols(k).transpose() * (J.transpose() * r);
  return V_.leftCols(k) * c.cwiseQuotient(s_.head(k).cwiseAbs2());
}

Eigen::VectorXd DesignSvd::leverages(const Eigen::MatrixXd& J, int rank) const {
  const int k = std::clamp(rank, 0, static_cast<int>(s_.size()));
  const Eigen::MatrixXd U = J * (V_.leftCols(k) * s_.head(k).cwiseInverse().asDiagonal());
  return U.rowwise().squaredNorm();
}

Eigen::VectorXd truncated_solve(const Eigen::MatrixXd& J, const Eigen::VectorXd& r, int rank) {
  return DesignSvd(J).solve(J, r, rank);
}

Eigen::VectorXd leverages(const Eigen::MatrixXd& J, int rank) {
  return DesignSvd(J).leverages(J, rank);
}

std::vector<int> outlier_rows(const Eigen::VectorXd& t, int columns, double scale_floor) {
  std::vector<int> out;
  const int n = static_cast<int>(t.size());
  if (n < columns + 4) return out;
  std::vector<double> a(t.data(), t.data() + n);
  for (double& v : a) v = std::abs(v);
  std::nth_element(a.begin(), a.begin() + n / 2, a.end());
  double median = a[n / 2];
  if (n % 2 == 0) median = 0.5 * (median + *std::max_element(a.begin(), a.begin() + n / 2));
  const double s = std::max(1.4826 * median, scale_floor);
  for (int i = 0; i < n; ++i)
    if (std::abs(t(i)) > kOutlierThreshold * s) out.push_back(i);
  return out;
}

}  // namespace calstand::calibration
