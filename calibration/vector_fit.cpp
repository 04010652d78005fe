#include "calibration/vector_fit.hpp"

#include <Eigen/LU>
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

// The 12 unknowns and their covariance from the per-axis fits (see the header).
struct AxisFits {
  Vector12d m = Vector12d::Zero();  // M row-major, B
  Matrix12d cov = Matrix12d::Zero();
  Eigen::MatrixXd resid, resid_w;  // n × 3: in the triad's units, and weighted
  Eigen::VectorXd h_max;           // per row, the largest leverage over the axes
  double worst_condition = 0.0;
  int rank = 12;
};

// Axis j: (y_j − x_j)/r0 = Σ_k M_jk x_k/r0 + B_j/r0 with row weights 1/σ_j.
bool fit_axis(const std::vector<Observation>& rows, const Eigen::MatrixXd& X, double r0,
              bool stated, int j, AxisFits& a) {
  const Eigen::Index n = X.rows();
  Eigen::VectorXd w(n), b(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const Observation& o = rows[static_cast<std::size_t>(i)];
    w(i) = stated ? r0 / std::sqrt((*o.cov_y)(j, j)) : 1.0;
    b(i) = (o.y(j) - o.x(j)) / r0;
  }
  const Eigen::MatrixXd Xw = w.asDiagonal() * X;
  const DesignSvd svd(Xw);
  const Eigen::VectorXd& s = svd.singular_values();
  int rank = 0;
  while (rank < static_cast<int>(s.size()) && s(rank) > kRelativeRankThreshold * s(0)) ++rank;
  if (rank < 4) {
    a.rank = 3 * rank;
    return false;
  }
  a.worst_condition = std::max(a.worst_condition, s(0) / s(3));
  const Eigen::VectorXd bw = w.cwiseProduct(b);
  const Eigen::Vector4d c = svd.solve(Xw, bw, 4);
  const Eigen::VectorXd rw = bw - Xw * c;
  const double s2 = stated ? 1.0
                           : (n > 4 ? rw.squaredNorm() / static_cast<double>(n - 4)
                                    : std::numeric_limits<double>::quiet_NaN());
  const Eigen::Matrix4d V = svd.V();
  const Eigen::Matrix4d cj =
      V * s.head<4>().cwiseAbs2().cwiseInverse().asDiagonal() * V.transpose() * s2;
  // Unknowns of axis j: M_j0, M_j1, M_j2 (dimensionless), B_j = r0 · c(3).
  const int idx[4] = {3 * j, 3 * j + 1, 3 * j + 2, 9 + j};
  const double scale[4] = {1.0, 1.0, 1.0, r0};
  for (int p = 0; p < 4; ++p) {
    a.m(idx[p]) = c(p) * scale[p];
    for (int q = 0; q < 4; ++q) a.cov(idx[p], idx[q]) = cj(p, q) * scale[p] * scale[q];
  }
  a.resid.col(j) = (b - X * c) * r0;
  a.resid_w.col(j) = rw;
  a.h_max = a.h_max.cwiseMax(svd.leverages(Xw, 4));
  return true;
}

// Covariance of θ: F cov Fᵀ, F = ∂θ/∂m by central differences (θ is smooth in m; a step
// of 1e-6 leaves a truncation error ~1e-12 relative).
Matrix9d theta_covariance(const Vector12d& m, const Matrix12d& cov, double r0) {
  Eigen::Matrix<double, 9, 12> F;
  for (int k = 0; k < 12; ++k) {
    const double hstep = k < 9 ? 1e-6 : 1e-6 * r0;
    Vector12d mp = m, mm = m;
    mp(k) += hstep;
    mm(k) -= hstep;
    F.col(k) = (theta_of(mp) - theta_of(mm)) / (2 * hstep);
  }
  return F * cov * F.transpose();
}

// Residuals and outliers: a row is as bad as its worst axis. Residuals in scaled units (÷ r0)
// when no noise is stated, so the floor is relative to the signal.
void report_rows(TriadEstimate& t, const AxisFits& a, const std::vector<Observation>& rows,
                 bool stated) {
  const auto n = static_cast<Eigen::Index>(rows.size());
  t.residuals.resize(rows.size());
  for (Eigen::Index i = 0; i < n; ++i)
    t.residuals[static_cast<std::size_t>(i)] = a.resid.row(i).norm();
  t.residual_rms = n > 0 ? std::sqrt(a.resid.squaredNorm() / (3.0 * static_cast<double>(n))) : 0.0;
  Eigen::VectorXd stud(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const double d = std::sqrt(std::max(1.0 - a.h_max(i), 1e-12));
    Eigen::Index jmax = 0;
    a.resid_w.row(i).cwiseAbs().maxCoeff(&jmax);
    stud(i) = a.resid_w(i, jmax) / d;
  }
  t.studentized_residuals.assign(stud.data(), stud.data() + n);
  for (const auto& o : rows) t.row_positions.push_back(o.position_index);
  for (int i : outlier_rows(stud, 4, stated ? 1.0 : 1e-12))
    t.outlier_rows.push_back(rows[static_cast<std::size_t>(i)].position_index);
}

}  // namespace

TriadEstimate solve_vector(const std::vector<Observation>& rows) {
  TriadEstimate t;
  const auto n = static_cast<Eigen::Index>(rows.size());
  const double r0 = reference_magnitude(rows);
  const bool stated = noise_stated(rows);
  Eigen::MatrixXd X(n, 4);
  for (Eigen::Index i = 0; i < n; ++i)
    X.row(i) << (rows[static_cast<std::size_t>(i)].x / r0).transpose(), 1.0;
  AxisFits a;
  a.resid.resize(n, 3);
  a.resid_w.resize(n, 3);
  a.h_max = Eigen::VectorXd::Zero(n);
  for (int j = 0; j < 3; ++j)
    if (!fit_axis(rows, X, r0, stated, j, a)) break;
  t.rows = static_cast<int>(n);
  t.rank = a.rank;
  if (a.rank < 12) {
    t.identifiable = false;
    t.reason = "vector method: the reference vectors do not span 3-D (rank " +
               std::to_string(a.rank / 3) + " of the 4-column design)";
    return t;
  }
  t.condition_number = a.worst_condition;
  t.sigma_from_residuals = !stated;
  Eigen::Matrix3d M;
  for (int i = 0; i < 9; ++i) M(i / 3, i % 3) = a.m(i);
  t.misalignment = M;
  t.theta = theta_of(a.m);
  t.estimated.fill(true);
  t.covariance = theta_covariance(a.m, a.cov, r0);
  for (int i = 0; i < 9; ++i) t.sigma(i) = std::sqrt(t.covariance(i, i));
  report_rows(t, a, rows, stated);
  t.compensation_matrix = (Eigen::Matrix3d::Identity() + M).inverse();
  t.compensation_bias = a.m.tail<3>();
  return t;
}

}  // namespace calstand::calibration
