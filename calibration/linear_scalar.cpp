#include "calibration/linear_scalar.hpp"

#include <cmath>

#include "calibration/least_squares.hpp"
#include "calibration/observability.hpp"
#include "calibration/scalar_regressors.hpp"
#include "calibration/scalar_report.hpp"
#include "calibration/scale_model.hpp"

namespace calstand::calibration {

namespace {

TriadEstimate fit_linear(const std::vector<Observation>& rows) {
  const int n = static_cast<int>(rows.size());
  ScalarFit fit;
  fit.r0 = reference_magnitude(rows);
  fit.stated = noise_stated(rows);
  fit.J_w.resize(n, 9);
  Eigen::VectorXd lhs_w(n), w(n);
  Eigen::MatrixXd X(n, 9);
  Eigen::VectorXd lhs(n);
  for (int i = 0; i < n; ++i) {
    const Observation& o = rows[i];
    const double xn = o.x.norm();
    Eigen::Matrix<double, 1, 9> row = scalar_regressor_row(o.x / xn);
    row.head<3>() *= fit.r0 / xn;
    X.row(i) = row;
    lhs(i) = scalar_observation(o.y, xn);
    if (o.residual == NormResidual::squared) {
      // E|y|² = |ȳ|² + tr C: the corrected left side is unbiased; its exact variance is that
      // of a Gaussian quadratic form, evaluated at ȳ ≈ x (not at y: a fixed weight).
      const Eigen::Matrix3d& C = *o.cov_y;
      lhs(i) -= 0.5 * C.trace() / (xn * xn);
      w(i) = 2.0 * xn * xn / std::sqrt(4.0 * o.x.dot(C * o.x) + 2.0 * C.squaredNorm());
    } else {
      w(i) = fit.stated ? xn * xn / std::sqrt(o.y.dot(*o.cov_y * o.y)) : xn;
    }
  }
  fit.J_w = w.asDiagonal() * X;
  const DesignSvd svd(fit.J_w);
  const ObservabilityReport obs = analyse_observability(svd);
  Vector9d theta_s = svd.solve(fit.J_w, w.cwiseProduct(lhs), obs.rank);

  // Second pass: exactly, ½(|u|² − 1) = x̄ᵀMx̄ + b·x̄ + ½|M x̄ + b|². The last term is known
  // from the first estimate up to M's antisymmetric part (which no scalar method sees):
  // move ½|Ŝx̄ + b̂|² to the left side and solve again. This removes the avoidable
  // second-order bias; what stays is of order |W|·|M| (W the antisymmetric part).
  for (int i = 0; i < 9; ++i)
    if (!obs.estimable[i]) theta_s(i) = 0.0;
  Vector9d theta_phys = theta_s;
  theta_phys.head<3>() *= fit.r0;
  const Eigen::Matrix3d S = symmetric_factor(theta_phys) - Eigen::Matrix3d::Identity();
  for (int i = 0; i < n; ++i) {
    const double xn = rows[i].x.norm();
    const Eigen::Vector3d xb = rows[i].x / xn;
    lhs(i) -= 0.5 * (S * xb + theta_phys.head<3>() / xn).squaredNorm();
  }
  lhs_w = w.cwiseProduct(lhs);
  theta_s = svd.solve(fit.J_w, lhs_w, obs.rank);

  fit.r_w = lhs_w - fit.J_w * theta_s;
  fit.r_abs.resize(n);
  for (int i = 0; i < n; ++i) fit.r_abs(i) = (lhs(i) - X.row(i).dot(theta_s)) * rows[i].x.norm();

  TriadEstimate t;
  t.theta = theta_s;
  t.theta.head<3>() *= fit.r0;
  finish_scalar_estimate(t, fit, rows);
  return t;
}

}  // namespace

TriadEstimate solve_linear(const std::vector<Observation>& rows) {
  std::vector<Observation> norm_rows;
  norm_rows.reserve(rows.size());
  for (const auto& o : rows)
    if (o.residual == NormResidual::norm) norm_rows.push_back(o);
  if (norm_rows.empty() || norm_rows.size() == rows.size()) return fit_linear(rows);
  TriadEstimate sub = fit_linear(norm_rows);
  if (sub.rank == 9) return sub;
  TriadEstimate all = fit_linear(rows);
  return all.rank > sub.rank ? all : sub;
}

}  // namespace calstand::calibration
