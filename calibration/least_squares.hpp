#pragma once
// Shared pieces of the three fits: a truncated-SVD least-squares step, leverages, and the
// flagging of rows whose residual does not fit.
//
// Every fit here solves weighted least squares min ‖J δ − r‖ with J's rows already divided
// by each row's σ. Never through an explicit inverse of JᵀJ (squaring the condition number):
// the SVD J = U Σ Vᵀ gives δ = V_k Σ_k⁻¹ U_kᵀ r over the k leading directions, which is the
// minimum-norm solution when rank(J) = k < columns, so entries orthogonal to the null space
// are the same as in any least-squares solution.
//
// Outliers: a studentised residual t_i = r_i / √(1 − h_ii) (h the hat matrix' diagonal, so a
// row of high leverage is not excused for pulling the fit towards itself) is flagged when
// |t_i| > kOutlierThreshold · s, with the robust scale s = 1.4826 · median|t| floored at
// `scale_floor` (1 when the rows' σ are stated: never stricter than 5 stated sigma; a tiny
// floor relative to the signal when σ comes from the residuals, so that round-off of a
// noise-free fit is never flagged). Fewer than columns + 4 rows: nothing is flagged (the
// residuals cannot tell a bad row from a good one).

#include <Eigen/Core>
#include <vector>

namespace calstand::calibration {

inline constexpr double kOutlierThreshold = 5.0;

Eigen::VectorXd truncated_solve(const Eigen::MatrixXd& J, const Eigen::VectorXd& r, int rank);

// Diagonal of the hat matrix J (JᵀJ)⁺ Jᵀ over the `rank` leading singular directions.
Eigen::VectorXd leverages(const Eigen::MatrixXd& J, int rank);

// Row numbers (0-based into t) whose studentised residual t_i does not fit.
std::vector<int> outlier_rows(const Eigen::VectorXd& studentised, int columns, double scale_floor);

}  // namespace calstand::calibration
