#include "calibration/least_squares.hpp"

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>

namespace calstand::calibration {

Eigen::VectorXd truncated_solve(const Eigen::MatrixXd& J, const Eigen::VectorXd& r, int rank) {
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(J, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const int k = std::min<int>(rank, static_cast<int>(svd.singularValues().size()));
  const Eigen::VectorXd s = svd.singularValues().head(k);
  const Eigen::VectorXd c = (svd.matrixU().leftCols(k).transpose() * r).cwiseQuotient(s);
  return svd.matrixV().leftCols(k) * c;
}

Eigen::VectorXd leverages(const Eigen::MatrixXd& J, int rank) {
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(J, Eigen::ComputeThinU);
  const int k = std::min<int>(rank, static_cast<int>(svd.singularValues().size()));
  return svd.matrixU().leftCols(k).rowwise().squaredNorm();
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
