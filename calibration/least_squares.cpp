#include "calibration/least_squares.hpp"

#include <algorithm>
#include <cmath>

namespace calstand::calibration {

namespace {

Eigen::MatrixXd padded(const Eigen::MatrixXd& J) {
  if (J.rows() >= J.cols()) return J;
  Eigen::MatrixXd P = Eigen::MatrixXd::Zero(J.cols(), J.cols());
  P.topRows(J.rows()) = J;
  return P;
}

}  // namespace

TallSvd::TallSvd(const Eigen::MatrixXd& J) : rows_(J.rows()), qr_(padded(J)) {
  const Eigen::Index p = J.cols();
  const Eigen::MatrixXd R = qr_.matrixQR().topRows(p).triangularView<Eigen::Upper>();
  svd_.compute(R, Eigen::ComputeFullU | Eigen::ComputeFullV);
}

Eigen::VectorXd TallSvd::solve(const Eigen::VectorXd& r, int rank) const {
  const Eigen::Index p = svd_.cols();
  Eigen::VectorXd qtr = Eigen::VectorXd::Zero(qr_.rows());
  qtr.head(rows_) = r;
  qtr.applyOnTheLeft(qr_.householderQ().adjoint());
  const int k = std::clamp(rank, 0, static_cast<int>(p));
  const Eigen::VectorXd c = (svd_.matrixU().leftCols(k).transpose() * qtr.head(p))
                                .cwiseQuotient(svd_.singularValues().head(k));
  return svd_.matrixV().leftCols(k) * c;
}

Eigen::VectorXd TallSvd::leverages(const Eigen::MatrixXd& J, int rank) const {
  const int k = std::clamp(rank, 0, static_cast<int>(svd_.cols()));
  const Eigen::MatrixXd U =
      J * svd_.matrixV().leftCols(k) * svd_.singularValues().head(k).cwiseInverse().asDiagonal();
  return U.rowwise().squaredNorm();
}

Eigen::VectorXd truncated_solve(const Eigen::MatrixXd& J, const Eigen::VectorXd& r, int rank) {
  return TallSvd(J).solve(r, rank);
}

Eigen::VectorXd leverages(const Eigen::MatrixXd& J, int rank) {
  return TallSvd(J).leverages(J, rank);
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
