#pragma once
// The vector method (docs/calibration.md; past the paper): y = (I + M)·x + B fitted directly, 12
// unknowns (the full M, all six δ, and B). It needs accurate attitudes — the encoders' —
// because x is the reference vector in body axes, not only its length.
//
// Per axis j the rows are linear: (y_j − x_j)/r0 = Σ_k M_jk (x_k/r0) + B_j/r0, solved by
// truncated SVD with row weights 1/σ_j (σ_j² = Σ_y(j, j) stated, else 1 and the axis'
// residual variance scales the covariance). Axes are independent (Σ_y diagonal as
// positions.csv gives it). The affine design [x/r0, 1] must have rank 4 (references not on
// one plane), else the triad is not identifiable by this method.
//
// Reported: misalignment = M, compensation (I + M)⁻¹ and B, and the 9 scalar-method numbers
// θ = scalar_parameters_of(M, B) (bias, e_j = P_jj − 1, p_jk = 2 P_jk of the left polar
// factor P of I + M, so that every method reports the same quantities), with their
// covariance propagated from the 12 by the numerical Jacobian of that map.
// rank counts the 12 unknowns (12 when identifiable); condition_number is that of the
// weighted 4-column design (the worst axis); residuals are |y − ŷ| per row and
// residual_rms = √(mean of the squared components).

#include <vector>

#include "calibration/observations.hpp"
#include "calibration/triad_estimate.hpp"

namespace calstand::calibration {

TriadEstimate solve_vector(const std::vector<Observation>& rows);

}  // namespace calstand::calibration
