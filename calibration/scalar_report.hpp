#pragma once
// The diagnostics common to the two scalar (norm-based) fits, filled in once the estimate is
// found: rank, condition, what is unobservable, covariance and sigma, residuals, outliers.
//
// The fits work in scaled parameters θ_s = D⁻¹ θ with D = diag(r0, r0, r0, 1, …, 1): biases
// divided by the reference magnitude r0 (the paper's normalisation b = B/g, B/Ω) so that
// every column of the Jacobian is dimensionless and comparable — the observability
// threshold and the condition number are about the plan, not about units.
//
// Covariance of θ: D · (J_wᵀ J_w)⁺ · D, J_w the Jacobian with rows divided by their σ; when
// no per-step noise is stated (rows weighted as in absolute units with σ = 1) it is scaled
// by s² = ‖r_w‖² / (n − rank), the residual variance (sigma_from_residuals = true).
// Studentised residuals (outlier test) are z_score (r_w where it is empty) over √(1 − h_ii):
// the squared-norm rows' weighted residual is skewed at low signal-to-noise, their z_score
// is its normal approximation.

#include <Eigen/Core>
#include <vector>

#include "calibration/observations.hpp"
#include "calibration/triad_estimate.hpp"

namespace calstand::calibration {

struct ScalarFit {
  Eigen::MatrixXd J_w;      // n × 9, weighted, scaled parameters
  Eigen::VectorXd r_w;      // weighted residuals (measured − model), n
  Eigen::VectorXd r_abs;    // residuals in the triad's units, n
  Eigen::VectorXd z_score;  // empty, or per row a Gaussian-equivalent r_w (outlier test)
  Matrix9d extra_covariance = Matrix9d::Zero();  // scaled, added to (J_wᵀJ_w)⁺ (stated noise)
  double r0 = 1.0;                               // reference magnitude of the bias scaling
  bool stated = false;                           // rows weighted by their stated noise
};

// t.theta (physical) must hold the estimate; entries found unobservable are zeroed.
void finish_scalar_estimate(TriadEstimate& t, const ScalarFit& fit,
                            const std::vector<Observation>& rows);

// r0: the largest |x| of the rows.
double reference_magnitude(const std::vector<Observation>& rows);

}  // namespace calstand::calibration
