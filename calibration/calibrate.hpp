#pragma once
// The entry point of the calibration core: positions in, estimates out. No I/O, no clocks.
//
// linear:    the paper's eq. 1–4, regressors from the attitude, rank-revealing LS.
// nonlinear: |P⁻¹(y − B)| = |x|, attitude-free, started from the linear solution.
// vector:    y = (I + M)x + B fitted directly; needs accurate attitudes (encoders).

#include <optional>

#include "calibration/position.hpp"
#include "calibration/reference.hpp"
#include "calibration/triad_estimate.hpp"

namespace calstand::calibration {

struct SolveOptions {
  Method method = Method::nonlinear;
  AttitudeSource angles = AttitudeSource::encoder;
  Site site;
  bool latitude_known = false;  // without it the gyroscope is not identifiable
};

CalibrationResult calibrate(const Positions& positions, const SolveOptions& options);

// One triad of calibrate(), for a caller that needs only one (the live gyroscope re-solve).
// (Solving the two triads of standcal solve on two threads was measured slower: 6.5 against
// 5.8 ms a process, the second thread's start and wake-up on this VM cost more than it saves.)
TriadEstimate calibrate_triad(const Positions& positions, const SolveOptions& options, Triad triad);

}  // namespace calstand::calibration
