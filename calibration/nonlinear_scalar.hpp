#pragma once
// The exact scalar estimator (docs/calibration.md): |P⁻¹(y_i − B)| = |x_i| for the symmetric P(θ)
// of scale_model.hpp and the bias B. Only |x_i| enters (g, or the known rate), not the attitude, so
// stand-angle errors cannot reach the estimate; the attitude serves the linear starting point and
// the observability check (through the Jacobian's rank).
//
// Norm rows (NormResidual::norm): r_i = |z_i| − |x_i|, z_i = P⁻¹(y_i − B), with the Jacobian
// (u = z/|z|)
//   ∂r/∂B      = −uᵀ P⁻¹
//   ∂r/∂P_jk   = −(P⁻ᵀu)_j z_k   (P_jk and P_kj together for a pair: p_jk = 2 P_jk)
// Row weight 1/σ_i with σ_i² = uᵀ P⁻¹ Σ_y P⁻ᵀ u for a stated covariance of the mean, else
// 1 (equal absolute errors in the triad's units).
//
// Squared rows (NormResidual::squared, noise of the mean not small against |x|, see
// observations.hpp): q_i = |z_i|² − |x_i|² − tr C̃_i, C̃ = P⁻¹ Σ_y P⁻ᵀ, unbiased at the truth.
// Its Jacobian at the data, 2 zᵀ ∂z/∂θ, is correlated with q's own noise (both carry the
// row's noise linearly), and least squares with it would be biased by O(σ²/|x|) a row; so
// the row enters with the expected Jacobian instead, ∂E[q]/∂θ = 2|x| · (the norm row's
// Jacobian at z = x, u = x̂) — a fixed instrument that does not see the row's noise — and
// the weight 1/σ_q with the exact variance of a Gaussian quadratic form,
//   σ_q² = 4 xᵀ C̃ x + 2 tr(C̃²).
// The estimate solves Σ J_iᵀ r_i / σ_i² = 0 over both kinds of rows (the frozen-weight
// Gauss–Newton fixed point), so the line search's merit is the squared length of the
// Gauss–Newton correction in sigma units, ‖J_w δ‖², which vanishes exactly there (the cost
// ‖r_w‖² is not minimised by it: instrument rows and θ-dependent weights). Steps are
// truncated-SVD solves (the rank of the first Jacobian; unobservable directions are not
// moved), halved while the merit does not drop; started from solve_linear.
//
// Squared rows at second order: with Δ = θ̂ − θ and G_i = ∂z_i/∂θ, q_i(θ̂) carries
// 2 ñ_iᵀG_iΔ + ΔᵀG_iᵀG_iΔ beyond its first-order term. Where the fit leaves B uncertain by a
// sizeable part of |x| (Earth rate) these bias the estimate and widen its spread, so a second
// Gauss–Newton pass subtracts their expectation, b_i = tr(G_i Σ G_iᵀ) − (4/σ_i) xᵀC̃_i G_i Σ J_iᵀ
// (Σ the first pass' covariance, J_i the row's weighted instrument), and the reported
// covariance adds the variance they carry. When that addition exceeds 10 % of any variance
// the expansion is not trusted: the squared rows are left out (unless the others resolve
// less) and the fit is that of the norm rows. Before all this, the start's B is refined by the
// algebraic sphere fit of the squared rows (refined_start in the .cpp): from a start off by a
// good part of |x| the sphere fit has more than one root. docs/calibration.md §5 has the
// measurements behind these choices.

#include <vector>

#include "calibration/observations.hpp"
#include "calibration/triad_estimate.hpp"

namespace calstand::calibration {

TriadEstimate solve_nonlinear(const std::vector<Observation>& rows);

// What solve_nonlinear will make of rows whose noise is stated, predicted from the design at
// the truth (P = I, B = 0; every y is taken as its x, the rows' y is not read): the rows it
// uses — the squared rows are left out by the same second-order limit, evaluated there —
// their weighted design J_w (scaled parameters, biases in units of r0) and the squared rows'
// second-order covariance. The covariance the fit will report is then (J_wᵀJ_w)⁺ + extra,
// scaled by D = diag(r0, r0, r0, 1, …, 1). plan-check predicts with this
// (planning/plan_observability.hpp), so its expected sigma and the solver share one rule.
struct NonlinearPrediction {
  std::vector<Observation> rows;  // the rows the fit uses
  int squared_rows_left_out = 0;  // by the second-order limit
  // The largest share the squared rows' second-order terms add to a variance, the quantity the
  // limit (10 %) is on: how far a plan is from it. 0 without squared rows.
  double second_order_share = 0.0;
  double r0 = 1.0;
  Eigen::MatrixXd J_w;
  Matrix9d extra_covariance = Matrix9d::Zero();
};
NonlinearPrediction predict_nonlinear(const std::vector<Observation>& rows);

// The same from a given start (physical θ); for tests and for callers with a better start.
TriadEstimate solve_nonlinear_from(const std::vector<Observation>& rows,
                                   const Vector9d& theta_start);

}  // namespace calstand::calibration
