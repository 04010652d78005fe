#pragma once
// Whether an Allan curve resolves the rate random walk K, and if not, what can honestly be
// said about it (docs/noise-and-ekf.md, "A recording too short for the random walk").
//
// The fit leaves K at 0 when the curve never rises with slope +½ — typically a recording too
// short for the walk to outgrow the white noise and bias instability. 0 is not a measurement:
// Kalibr reads it as a bias that never drifts. What the curve does bound: a walk with
// K²τ/3 above the upper confidence bound of σ²(τ_max) would have shown at the longest τ, so
// K ≤ √(3/τ_max)·σ_upper(τ_max) — the value standcal writes in its place, flagged.
#include "calibration/noise/allan.hpp"
#include "calibration/noise/noise_fit.hpp"

namespace calstand::standcal {

struct RandomWalkCheck {
  bool resolved = true;
  double upper_bound = 0.0;      // K ≤ this, from the longest τ (only when not resolved)
  double tau_max_s = 0.0;        // longest τ of the curve
  double tau_needed_s = 0.0;     // τ the curve must reach to measure a K as large as upper_bound
  double record_needed_s = 0.0;  // = 4·tau_needed_s (the τ grid stops at a quarter of the record)
};

// K counts as resolved when the fit kept it (not clamped to 0), it stands out of its own 1σ
// at least twice (K ≥ 2σ_K), and it is the largest fitted term at two τ of the curve or more
// (one alone is the last point or two, with a few degrees of freedom: a chance high there
// is not a slope).
// Otherwise tau_needed_s is where a walk of the upper bound would cross the rest of the fitted
// model (white noise and bias instability), times 4 for two octaves of +½ slope to fit — and at
// least 4·τ_max: a smaller true K crosses later (as 1/K against white noise, 1/K² against bias
// instability), so this is the least that could do.
RandomWalkCheck check_random_walk(const noise::AllanCurve& curve, const noise::NoiseFit& fit);

}  // namespace calstand::standcal
