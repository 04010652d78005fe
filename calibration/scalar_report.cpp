#include "calibration/scalar_report.hpp"

#include <Eigen/LU>
#include <cmath>
#include <limits>

#include "calibration/least_squares.hpp"
#include "calibration/observability.hpp"
#include "calibration/scale_model.hpp"

namespace calstand::calibration {

double reference_magnitude(const std::vector<Observation>& rows) {
  double r0 = 0.0;
  for (const auto& o : rows) r0 = std::max(r0, o.x.norm());
  return r0;
}

void finish_scalar_estimate(TriadEstimate& t, const ScalarFit& fit,
                            const std::vector<Observation>& rows) {
  const int n = static_cast<int>(fit.r_w.size());
  const DesignSvd svd(fit.J_w);
  const ObservabilityReport obs = analyse_observability(svd);
  t.rows = n;
  t.rank = obs.rank;
  t.condition_number = obs.condition_number;
  t.unobservable = obs.unobservable;
  t.estimated = obs.estimable;
  t.sigma_from_residuals = !fit.stated;

  double s2 = 1.0;
  if (!fit.stated)
    s2 = n > obs.rank ? fit.r_w.squaredNorm() / (n - obs.rank)
                      : std::numeric_limits<double>::quiet_NaN();
  Vector9d D = Vector9d::Ones();
  D.head<3>().setConstant(fit.r0);
  Matrix9d cov_unit = obs.covariance_unit + fit.extra_covariance;
  for (int i = 0; i < 9; ++i)
    if (!t.estimated[i]) cov_unit.row(i).setZero(), cov_unit.col(i).setZero();
  t.covariance = D.asDiagonal() * cov_unit * D.asDiagonal() * s2;
  for (int i = 0; i < 9; ++i) {
    if (!t.estimated[i]) t.theta(i) = 0.0;
    t.sigma(i) = t.estimated[i] ? std::sqrt(t.covariance(i, i)) : 0.0;
  }

  t.residuals.assign(fit.r_abs.data(), fit.r_abs.data() + n);
  t.residual_rms = n > 0 ? std::sqrt(fit.r_abs.squaredNorm() / n) : 0.0;

  const Eigen::VectorXd h = svd.leverages(fit.J_w, obs.rank);
  const Eigen::VectorXd& t_w = fit.z_score.size() == n ? fit.z_score : fit.r_w;
  Eigen::VectorXd stud(n);
  for (int i = 0; i < n; ++i) stud(i) = t_w(i) / std::sqrt(std::max(1.0 - h(i), 1e-12));
  const double floor = fit.stated ? 1.0 : 1e-12 * fit.r0;
  t.studentized_residuals.assign(stud.data(), stud.data() + n);
  t.row_positions.clear();
  for (const auto& o : rows) t.row_positions.push_back(o.position_index);
  t.outlier_rows.clear();
  for (int i : outlier_rows(stud, obs.rank, floor))
    t.outlier_rows.push_back(rows[i].position_index);

  // Compensation x̂ = P⁻¹ (y − B) with what was estimated (the rest taken as zero).
  t.compensation_matrix = symmetric_factor(t.theta).inverse();
  t.compensation_bias = t.theta.head<3>();
}

}  // namespace calstand::calibration
