#include "calibration/vector_fit.hpp"

#include <Eigen/LU>
#include <Eigen/SVD>
#include <cmath>
#include <limits>

#include "calibration/least_squares.hpp"
#include "calibration/observability.hpp"
#include "calibration/scalar_report.hpp"
#include "calibration/scale_model.hpp"

namespace calstand::calibration {

namespace {

using Vector12d = Eigen::Matrix<double, 12, 1>;
using Matrix12d = Eigen::Matrix<double, 12, 12>;

// θ (9) of the 12 = [M row-major (9), B (3)].
Vector9d theta_of(const Vector12d& m) {
  Eigen::Matrix3d M;
  for (int i = 0; i < 9; ++i) M(i / 3, i % 3) = m(i);
  return scalar_parameters_of(M, m.tail<3>());
}

}  // namespace

TriadEstimate solve_vector(const std::vector<Observation>& rows) {
  TriadEstimate t;
  const int n = static_cast<int>(rows.size());
  const double r0 = reference_magnitude(rows);
  const bool stated = noise_stated(rows);
  Eigen::MatrixXd X(n, 4);
  for (int i = 0; i < n; ++i) X.row(i) << (rows[i].x / r0).transpose(), 1.0;

  Vector12d m = Vector12d::Zero();  // M row-major, B
  Matrix12d cov = Matrix12d::Zero();
  Eigen::MatrixXd resid(n, 3), resid_w(n, 3);
  double worst_condition = 0.0;
  int rank_all = 12;
  Eigen::VectorXd h_max = Eigen::VectorXd::Zero(n);
  for (int j = 0; j < 3; ++j) {
    Eigen::VectorXd w(n), b(n);
    for (int i = 0; i < n; ++i) {
      w(i) = stated ? r0 / std::sqrt((*rows[i].cov_y)(j, j)) : 1.0;
      b(i) = (rows[i].y(j) - rows[i].x(j)) / r0;
    }
    const Eigen::MatrixXd Xw = w.asDiagonal() * X;
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(Xw, Eigen::ComputeThinU | Eigen::ComputeThinV);
    const Eigen::VectorXd s = svd.singularValues();
    int rank = 0;
    while (rank < static_cast<int>(s.size()) && s(rank) > kRelativeRankThreshold * s(0)) ++rank;
    if (rank < 4) {
      rank_all = 3 * rank;
      break;
    }
    worst_condition = std::max(worst_condition, s(0) / s(3));
    const Eigen::Vector4d c = truncated_solve(Xw, w.cwiseProduct(b), 4);
    const Eigen::VectorXd rw = w.cwiseProduct(b) - Xw * c;
    const double s2 = stated ? 1.0 : (n > 4 ? rw.squaredNorm() / (n - 4) : std::numeric_limits<double>::quiet_NaN());
    const Eigen::Matrix4d V = svd.matrixV();
    const Eigen::Matrix4d cj = V * s.head<4>().cwiseAbs2().cwiseInverse().asDiagonal() * V.transpose() * s2;
    // Unknowns of axis j: M_j0, M_j1, M_j2 (dimensionless), B_j = r0 · c(3).
    const int idx[4] = {3 * j, 3 * j + 1, 3 * j + 2, 9 + j};
    const double scale[4] = {1.0, 1.0, 1.0, r0};
    for (int a = 0; a < 4; ++a) {
      m(idx[a]) = c(a) * scale[a];
      for (int b2 = 0; b2 < 4; ++b2) cov(idx[a], idx[b2]) = cj(a, b2) * scale[a] * scale[b2];
    }
    resid.col(j) = (b - X * c) * r0;
    resid_w.col(j) = rw;
    h_max = h_max.cwiseMax(leverages(Xw, 4));
  }
  t.rows = n;
  t.rank = rank_all;
  if (rank_all < 12) {
    t.identifiable = false;
    t.reason = "vector method: the reference vectors do not span 3-D (rank " + std::to_string(rank_all / 3) +
               " of the 4-column design)";
    return t;
  }
  t.condition_number = worst_condition;
  t.sigma_from_residuals = !stated;
  Eigen::Matrix3d M;
  for (int i = 0; i < 9; ++i) M(i / 3, i % 3) = m(i);
  t.misalignment = M;
  t.theta = theta_of(m);
  t.estimated.fill(true);

  // Covariance of θ: F cov Fᵀ, F = ∂θ/∂m by central differences (θ is smooth in m; a step
  // of 1e-6 leaves a truncation error ~1e-12 relative).
  Eigen::Matrix<double, 9, 12> F;
  for (int k = 0; k < 12; ++k) {
    const double hstep = k < 9 ? 1e-6 : 1e-6 * r0;
    Vector12d mp = m, mm = m;
    mp(k) += hstep;
    mm(k) -= hstep;
    F.col(k) = (theta_of(mp) - theta_of(mm)) / (2 * hstep);
  }
  t.covariance = F * cov * F.transpose();
  for (int i = 0; i < 9; ++i) t.sigma(i) = std::sqrt(t.covariance(i, i));

  t.residuals.resize(n);
  for (int i = 0; i < n; ++i) t.residuals[i] = resid.row(i).norm();
  t.residual_rms = n > 0 ? std::sqrt(resid.squaredNorm() / (3.0 * n)) : 0.0;

  // Outliers: a row is as bad as its worst axis. Residuals in scaled units (÷ r0) when no
  // noise is stated, so the floor is relative to the signal.
  Eigen::VectorXd stud(n);
  for (int i = 0; i < n; ++i) {
    const double d = std::sqrt(std::max(1.0 - h_max(i), 1e-12));
    Eigen::Index jmax = 0;
    resid_w.row(i).cwiseAbs().maxCoeff(&jmax);
    stud(i) = resid_w(i, jmax) / d;
  }
  t.studentized_residuals.assign(stud.data(), stud.data() + n);
  for (const auto& o : rows) t.row_positions.push_back(o.position_index);
  for (int i : outlier_rows(stud, 4, stated ? 1.0 : 1e-12)) t.outlier_rows.push_back(rows[i].position_index);

  t.compensation_matrix = (Eigen::Matrix3d::Identity() + M).inverse();
  t.compensation_bias = m.tail<3>();
  return t;
}

}  // namespace calstand::calibration
