#pragma once
// Shared pieces of the three fits: a rank-truncated least-squares solve through the SVD of a
// tall design, leverages, and the flagging of rows whose residual does not fit.
//
// Every fit here solves weighted least squares min ‖J δ − r‖ with J's rows already divided
// by each row's σ. Never through an explicit inverse of JᵀJ (squaring the condition number):
// the SVD J = U Σ Vᵀ gives δ = V_k Σ_k⁻¹ U_kᵀ r over the k leading directions, which is the
// minimum-norm solution when rank(J) = k < columns, so entries orthogonal to the null space
// are the same as in any least-squares solution.
//
// The SVD of the n × p design (n rows ≫ p = 9 or 4 columns) is taken through its QR:
// J = Q R (Householder, Q kept as reflectors, never formed), then the SVD of the small p × p
// R = U_R Σ Vᵀ, so that J = (Q U_R) Σ Vᵀ: the same Σ and V as a Jacobi SVD of J itself
// (to rounding), in O(n p²) and without an n × p U. Uᵀr is Q's reflectors applied to r; the
// leverages are the rows of U_k = J V_k Σ_k⁻¹.
//
// Outliers: a studentised residual t_i = r_i / √(1 − h_ii) (h the hat matrix' diagonal, so a
// row of high leverage is not excused for pulling the fit towards itself) is flagged when
// |t_i| > kOutlierThreshold · s, with the robust scale s = 1.4826 · median|t| floored at
// `scale_floor` (1 when the rows' σ are stated: never stricter than 5 stated sigma; a tiny
// floor relative to the signal when σ comes from the residuals, so that round-off of a
// noise-free fit is never flagged). Fewer than columns + 4 rows: nothing is flagged (the
// residuals cannot tell a bad row from a good one).

#include <Eigen/Core>
#include <Eigen/QR>
#include <Eigen/SVD>
#include <vector>

namespace calstand::calibration {

inline constexpr double kOutlierThreshold = 5.0;

// The SVD of a tall matrix through its QR (see above). A matrix with fewer rows than columns
// is padded with zero rows, so that V is always p × p.
class TallSvd {
 public:
  explicit TallSvd(const Eigen::MatrixXd& J);

  const Eigen::VectorXd& singular_values() const { return svd_.singularValues(); }
  const Eigen::MatrixXd& V() const { return svd_.matrixV(); }  // p × p

  // The minimum-norm least-squares solution over the `rank` leading singular directions.
  Eigen::VectorXd solve(const Eigen::VectorXd& r, int rank) const;

  // Diagonal of the hat matrix J (JᵀJ)⁺ Jᵀ over the `rank` leading directions; J the matrix
  // this was built from.
  Eigen::VectorXd leverages(const Eigen::MatrixXd& J, int rank) const;

 private:
  Eigen::Index rows_;
  Eigen::HouseholderQR<Eigen::MatrixXd> qr_;
  Eigen::JacobiSVD<Eigen::MatrixXd> svd_;
};

Eigen::VectorXd truncated_solve(const Eigen::MatrixXd& J, const Eigen::VectorXd& r, int rank);

// Diagonal of the hat matrix J (JᵀJ)⁺ Jᵀ over the `rank` leading singular directions.
Eigen::VectorXd leverages(const Eigen::MatrixXd& J, int rank);

// Row numbers (0-based into t) whose studentised residual t_i does not fit.
std::vector<int> outlier_rows(const Eigen::VectorXd& studentised, int columns, double scale_floor);

}  // namespace calstand::calibration
