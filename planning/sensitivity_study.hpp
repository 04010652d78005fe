#pragma once
// The paper's study (Avrutov & Mazepa 2012, Fig. 1–2; README.md `standcal sensitivity`): how
// far the linear scalar estimate (eq. 3–4, solved here exactly as the paper prints it:
// unweighted least squares, no correction pass) moves when the stand angles are off by Δ,
// solved once with the commanded angles (what the paper did) and once with the encoder
// angles (what calstand does). Rows built from commanded angles use them for everything a
// solver derives from angles: the attitude and, on rate steps, the spin axis.
//
// For each Δ the true angles are commanded + Δ on one axis, or on every axis at once (the
// paper's case); the IMU is a noise-free truth; the relative error of each parameter is
// (estimate − truth)/truth. To first order the commanded-angle error grows linearly with Δ
// (eq. 8: Δê ≈ (XᵀX)⁻¹(ΔXᵀ r − XᵀΔX ê)); the encoder-angle error stays at the linear
// method's own floor (its neglected second-order terms, |M x̄ + b|²/2), independent of Δ.

#include <vector>

#include "calibration/reference.hpp"
#include "calibration/stand_chain.hpp"
#include "calibration/triad_estimate.hpp"
#include "planning/imu_truth.hpp"
#include "planning/plan.hpp"

namespace calstand::plans {

struct SensitivityOptions {
  std::vector<double> deltas_arcsec;  // e.g. 0, 5, …, 60
  int axis = -1;                      // chain index, or -1 for every axis at once
  calibration::Site site;
};

struct SensitivityPoint {
  double delta_arcsec = 0.0;
  calibration::Triad triad = calibration::Triad::accelerometer;
  int parameter = 0;  // index into calibration::kParameterNames
  double truth = 0.0;
  double estimate_commanded = 0.0, estimate_encoder = 0.0;
  double relative_error_commanded = 0.0, relative_error_encoder = 0.0;
  bool estimated = true;  // false: the plan cannot resolve this parameter (no errors given)
};

// Points in the order Δ, triad (accelerometer first), parameter.
std::vector<SensitivityPoint> run_sensitivity(const Plan& plan,
                                              const calibration::StandChain& chain,
                                              const ImuTruth& truth,
                                              const SensitivityOptions& options);

// Largest reference rate magnitude of the plan's rate steps on that stand (rad/s), or Earth
// rate when it has none: the scale of the default gyroscope bias of paper_truth().
double plan_reference_rate_radps(const Plan& plan, const calibration::StandChain& chain,
                                 const calibration::Site& site);

}  // namespace calstand::plans
