#pragma once
// Shared pieces of the three fits: a rank-truncated least-squares solve through the SVD of a
// design, leverages, and the flagging of rows whose residual does not fit.
//
// Every fit here solves weighted least squares min ‖J δ − r‖ with J's rows already divided
// by each row's σ and its columns scaled to comparable, dimensionless units (biases over the
// reference magnitude). The SVD J = U Σ Vᵀ gives δ = V_k Σ_k⁻¹ U_kᵀ r over the k leading
// directions, the minimum-norm solution when rank(J) = k < columns, so entries orthogonal to
// the null space are the same as in any least-squares solution.
//
// Σ and V come from the whitened normal equations: the eigen-decomposition of the p × p Gram
// matrix JᵀJ = V Σ² Vᵀ (p = 9 or 4), so that Uᵀr = Σ⁻¹ Vᵀ(Jᵀr) and no n × p U, QR or copy of
// J is formed — 45 multiply-adds a row instead of a Householder QR's ~160 and its copy of J,
// which a 1,000-row solve does a dozen times. Squaring the condition number is harmless here:
// the designs are whitened and scaled, the parameters kept are resolved to within 10⁴ of the
// best direction (kRelativeRankThreshold), so λ_k/λ_max ≥ 10⁻⁸ stands far above the Gram
// matrix's rounding (~n ε λ_max), and a condition number κ costs ~ε κ² in the solution —
// 10⁻¹⁰ at κ = 10³, against parameter sigma of 10⁻⁵ and more.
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

// Σ and V of a design J (n × p) from its Gram matrix (see above). Any n, also n < p.
class DesignSvd {
 public:
  explicit DesignSvd(const Eigen::MatrixXd& J);

  const Eigen::VectorXd& singular_values() const { return s_; }  // decreasing
  const Eigen::MatrixXd& V() const { return V_; }                // p × p, columns as s

  // The minimum-norm least-squares solution of J δ ≈ r over the `rank` leading directions;
  // J the matrix this was built from.
  Eigen::VectorXd solve(const Eigen::MatrixXd& J, const Eigen::VectorXd& r, int rank) const;

  // Diagonal of the hat matrix J (JᵀJ)⁺ Jᵀ over the `rank` leading directions.
  Eigen::VectorXd leverages(const Eigen::MatrixXd& J, int rank) const;

 private:
  Eigen::VectorXd s_;
  Eigen::MatrixXd V_;
};

Eigen::VectorXd truncated_solve(const Eigen::MatrixXd& J, const Eigen::VectorXd& r, int rank);

// Diagonal of the hat matrix J (JᵀJ)⁺ Jᵀ over the `rank` leading singular directions.
Eigen::VectorXd leverages(const Eigen::MatrixXd& J, int rank);

// Row numbers (0-based into t) whose studentised residual t_i does not fit.
std::vector<int> outlier_rows(const Eigen::VectorXd& t, int columns, double scale_floor);

}  // namespace calstand::calibration
