#pragma once
// The IEEE Std 952 noise model fitted to an Allan curve (docs/noise-and-ekf.md):
//
//   σ²(τ) = 3Q²/τ² + N²/τ + (2 ln 2/π)·B² + K²τ/3 + R²τ²/2
//
// The model is linear in c = (Q², N², B², K², R²) ≥ 0, so the fit is a non-negative least
// squares (Lawson–Hanson active set) on the Allan variances, each row weighted by 1/sd(σ̂²)
// with sd(σ̂²) = σ²_model(τ)·√(2/edf(τ)) — the χ² spread that also gives the confidence bounds.
// Weights start from the measured σ̂² and are then recomputed from the model (iteratively
// reweighted, `iterations` times) because weights from the data favour points that came out
// low by chance. After each pass every point is assigned the noise type of its largest
// fitted term (Q → white PM, N → white FM, B → flicker FM, K and R → random-walk FM) and
// its edf and bounds are recomputed (set_confidence) — so the bounds in the output match the
// noise actually present at that τ.
//
// Units for a channel whose samples are in u (rad/s for a gyro, m/s² for an accelerometer):
//   Q  quantization           u·s          gyro rad            accel m/s
//   N  white noise            u/√Hz        gyro rad/s/√Hz      accel m/s²/√Hz
//        (angle random walk = N in rad/√s; velocity random walk = N in m/s/√s)
//   B  bias instability       u            gyro rad/s          accel m/s²
//   K  rate random walk       u·√Hz / s    gyro rad/s²/√Hz     accel m/s³/√Hz
//        (= u/s/√Hz: the PSD of the bias derivative is K²)
//   R  rate ramp              u/s          gyro rad/s²         accel m/s³
// N² is the two-sided PSD of the white rate noise (samples of variance σ_y² at rate f_s have
// N² = σ_y²/f_s and σ²(τ) = N²/τ), K² that of the bias derivative — the definitions of
// IEEE 952 and of Kalibr's noise density and random walk.
// A term the data cannot support comes out exactly 0 (NNLS boundary); `resolved` says so.

#include <array>
#include <vector>

#include "calibration/noise/allan.hpp"

namespace calstand::noise {

struct NoiseTerms {
  double quantization = 0.0;            // Q
  double white = 0.0;                   // N
  double bias_instability = 0.0;        // B
  double bias_instability_tau_s = 0.0;  // τ at the minimum of the fitted σ(τ) in the τ range
  double random_walk = 0.0;             // K
  double ramp = 0.0;                    // R
};

// The model's σ²(τ) for the given terms.
double model_avar(const NoiseTerms& terms, double tau_s);

struct NoiseFitOptions {
  int iterations = 4;             // reweighting passes after the first
  bool refine_confidence = true;  // re-assign per-point noise types and bounds
  double confidence = 0.682689492137086;
};

struct NoiseFit {
  NoiseTerms terms;
  std::array<bool, 5> resolved{};   // Q, N, B, K, R: false when clamped to 0
  std::array<double, 5> sigma{};    // 1σ of Q, N, B, K, R from the weighted fit (0 if not
                                    // resolved); assumes the points independent, which
                                    // adjacent octaves are not quite: read as a lower bound
  std::vector<NoiseType> dominant;  // per point of the curve
  double chi2_per_dof = 0.0;        // weighted residual; ≫ 1 means the model is wrong
};

// Fits the curve's points (needs ≥ 1 point; with fewer than 5 points some terms stay 0).
// With refine_confidence the curve's edf/bounds are updated in place.
NoiseFit fit_noise_model(AllanCurve& curve, const NoiseFitOptions& options = {});

// Non-negative least squares min |A x − b|, x ≥ 0 (Lawson & Hanson 1974, ch. 23). Columns
// are scaled to unit norm internally. Exposed for the tests.
std::vector<double> nnls(const std::vector<std::vector<double>>& A, const std::vector<double>& b);

}  // namespace calstand::noise
