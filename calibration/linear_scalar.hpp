#pragma once
// The paper's linear scalar estimator (eq. 1–4), generalised to rows of different reference
// magnitude (gyroscope rate steps at several rates next to Earth-rate rows).
//
// Row i: ½(|y_i|²/|x_i|² − 1) = [x̄_i · r0/|x_i|, x̄², ȳ², z̄², x̄ȳ, x̄z̄, ȳz̄] · θ_s
// (scalar_regressors.hpp), θ_s = [B/r0, e, p]: with all |x_i| = r0 this is exactly the
// paper's G (or Ω) with b = B/g (B/Ω). The regressors come from the attitude, which is why
// this estimate is sensitive to stand-angle errors; it holds to first order in M and B.
// Exactly, ½(|u|² − 1) = x̄ᵀMx̄ + b·x̄ + ½|Mx̄ + b|²: a second pass moves the last term,
// evaluated with the first pass' symmetric estimate, to the left side. What remains is of
// order |W|·|M|, W the antisymmetric part of M that no scalar method can see.
//
// Weights: the left side's noise is σ_i = √(yᵀ Σ_y y)/|x|² for a stated mean covariance
// Σ_y; without one the rows are weighted by |x_i| so that every row counts as an equal
// absolute error in the triad's units (residuals are reported in those units too).
// Squared rows (observations.hpp: noise of the mean not small against |x|) are left out when
// the other rows resolve as many parameters as all rows do: the first-order expansion in
// b = B/|x| fails on exactly those rows (a MEMS gyroscope's bias is hundreds of Earth
// rates). Where they are needed, a squared row's left side is corrected by its expectation,
// ½(|y|² − tr Σ_y)/|x|² − ½, and weighted by the exact variance of that quadratic form at
// ȳ ≈ x, (4 xᵀΣ_y x + 2 tr Σ_y²)/(4|x|⁴). The nonlinear fit uses every row.
// Solved by truncated SVD (least_squares.hpp); unobservable directions are left out.

#include <vector>

#include "calibration/observations.hpp"
#include "calibration/triad_estimate.hpp"

namespace calstand::calibration {

TriadEstimate solve_linear(const std::vector<Observation>& rows);

}  // namespace calstand::calibration
