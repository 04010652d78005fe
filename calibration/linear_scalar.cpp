#include "calibration/linear_scalar.hpp"

#include <cmath>

#include "calibration/least_squares.hpp"
#include "calibration/observability.hpp"
#include "calibration/scalar_regressors.hpp"
#include "calibration/scalar_report.hpp"
#include "calibration/scale_model.hpp"

namespace calstand::calibration {

TriadEstimate solve_linear(const std::vector<Observation>& rows) {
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
    w(i) = fit.stated ? xn * xn / std::sqrt(o.y.dot(*o.cov_y * o.y)) : xn;
  }
  fit.J_w = w.asDiagonal() * X;
  const ObservabilityReport obs = analyse_observability(fit.J_w);
  Vector9d theta_s = truncated_solve(fit.J_w, w.cwiseProduct(lhs), obs.rank);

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
  theta_s = truncated_solve(fit.J_w, lhs_w, obs.rank);

  fit.r_w = lhs_w - fit.J_w * theta_s;
  fit.r_abs.resize(n);
  for (int i = 0; i < n; ++i) fit.r_abs(i) = (lhs(i) - X.row(i).dot(theta_s)) * rows[i].x.norm();

  TriadEstimate t;
  t.theta = theta_s;
  t.theta.head<3>() *= fit.r0;
  finish_scalar_estimate(t, fit, rows);
  return t;
}

}  // namespace calstand::calibration
