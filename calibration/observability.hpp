#pragma once
// Which of the 9 parameters of a triad a set of positions can resolve (docs/formats.md; "rank",
// "unobservable"), from the design matrix J (n × 9) of a least-squares fit.
//
// J's columns follow triad_estimate.hpp's parameter order and should be in comparable,
// dimensionless units (bias divided by the reference magnitude, as in the paper's
// normalisation); rows may be weighted by 1/σ. The SVD J = U Σ Vᵀ decides:
//   rank = #{σ_i > kRelativeRankThreshold · σ_max}
// A relative threshold (not machine epsilon) on purpose: a 6-position set taken with
// encoder angles a few arcseconds off makes the pair columns tiny but not zero, and a
// parameter resolved 10⁴ times worse than the best direction is not a calibration result.
// The null space N (the columns of V beyond the rank) names what is left out:
//   - parameter i is estimable when its unit vector is orthogonal to N
//     (‖Nᵀ e_i‖ ≤ kEstimableTolerance), and its least-squares estimate is then unique;
//   - a parameter that lies in N by itself is named alone ("nonorthogonality.xy");
//   - the rest of N is written in reduced row-echelon form, one combination per null
//     direction, largest coefficient magnitude 1, the first one positive, coefficients
//     below 5 % of the largest dropped
//     ("scale_error.x - nonorthogonality.xy").
// covariance_unit = (JᵀJ)⁺ restricted to the estimable parameters (rows and columns of the
// others are zero): the covariance for unit row noise. With rows weighted by 1/σ it is the
// covariance itself; with unweighted rows multiply by σ_row².
// condition_number = σ_max / σ_rank: the condition of the part that is estimated (the full
// matrix's is infinite when rank < 9, which `rank` already says).

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "calibration/least_squares.hpp"
#include "calibration/triad_estimate.hpp"

namespace calstand::calibration {

inline constexpr double kRelativeRankThreshold = 1e-4;
inline constexpr double kEstimableTolerance = 1e-3;

struct ObservabilityReport {
  int rank = 0;
  double condition_number = 0.0;
  std::array<bool, 9> estimable{};
  std::vector<std::string> unobservable;  // names or combinations, see above
  Matrix9d covariance_unit = Matrix9d::Zero();
  Eigen::MatrixXd null_space;  // 9 × (9 − rank), orthonormal columns
};

// J must have 9 columns (std::invalid_argument otherwise: a programming error).
ObservabilityReport analyse_observability(const Eigen::MatrixXd& J);
// The same from J's SVD, when the caller has it already (least_squares.hpp).
ObservabilityReport analyse_observability(const DesignSvd& svd);

// #{σ_i > kRelativeRankThreshold · σ_max} of singular values in decreasing order.
int numerical_rank(const Eigen::VectorXd& singular_values);

// The name of the combination vᵀθ (v a direction in parameter space), as described above.
std::string combination_name(const Vector9d& v);

}  // namespace calstand::calibration
