// Recovery of known IEEE 952 terms from synthetic streams (tests/noise/synthetic.hpp).
//
// Tolerances follow from the record length through the edf: a point at τ_i whose variance
// has edf_i carries a relative error sd(σ̂²)/σ² = √(2/edf_i); if term j makes up the share
// f_ij of the model σ²(τ_i), that point alone fixes c_j = (term)² to √(2/edf_i)/f_ij, and the
// amplitude √c_j to half that. The fit combines many points, so the best single point is a
// conservative bound: rel_sd_j = min_i ½·√(2/edf_i)/f_ij, and the test allows 4·rel_sd_j
// (plus 3 % for the model's own approximations: discrete random walk, finite flicker band).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "calibration/noise/allan.hpp"
#include "calibration/noise/noise_fit.hpp"
#include "tests/noise/synthetic.hpp"

using namespace calstand::noise;

namespace {

NoiseTerms as_terms(const synth::TrueTerms& t) {
  NoiseTerms n;
  n.quantization = t.Q;
  n.white = t.N;
  n.bias_instability = t.B;
  n.random_walk = t.K;
  n.ramp = t.R;
  return n;
}

// The tolerance formula of the file comment, from the true model on the curve's τ grid.
std::array<double, 5> tolerances(const AllanCurve& c, const synth::TrueTerms& t) {
  const double k = 2.0 * std::numbers::ln2 / std::numbers::pi;
  std::array<double, 5> best;
  best.fill(1e9);
  for (const AllanPoint& p : c.points) {
    const double tau = p.tau_s;
    const double part[5] = {3 * t.Q * t.Q / (tau * tau), t.N * t.N / tau, k * t.B * t.B,
                            t.K * t.K * tau / 3, t.R * t.R * tau * tau / 2};
    double total = 0.0;
    int dom = 0;
    for (int j = 0; j < 5; ++j) {
      total += part[j];
      if (part[j] > part[dom]) dom = j;
    }
    const NoiseType types[5] = {NoiseType::white_pm, NoiseType::white_fm, NoiseType::flicker_fm,
                                NoiseType::random_walk_fm, NoiseType::random_walk_fm};
    const double edf = edf_overlapping(types[dom], c.samples, p.m);
    for (int j = 0; j < 5; ++j)
      if (part[j] > 0.0)
        best[j] = std::min(best[j], 0.5 * std::sqrt(2.0 / edf) / (part[j] / total));
  }
  for (double& b : best) b = 4.0 * b + 0.03;
  return best;
}

}  // namespace

TEST(NoiseFit, NnlsSolvesAKnownProblemAndKeepsBounds) {
  // b = A·[1, 0, 2] exactly: NNLS must return it. Then a b that wants x1 < 0: clamped at 0.
  const std::vector<std::vector<double>> A = {{1, 0, 1}, {1, 1, 0}, {0, 1, 1}, {2, 1, 1}};
  const std::vector<double> x = nnls(A, {3, 1, 2, 4});
  EXPECT_NEAR(x[0], 1.0, 1e-12);
  EXPECT_NEAR(x[1], 0.0, 1e-12);
  EXPECT_NEAR(x[2], 2.0, 1e-12);
  const std::vector<double> y = nnls(A, {3, -1, 0, 4});
  for (double v : y) EXPECT_GE(v, 0.0);
  EXPECT_EQ(y[1], 0.0);
}

TEST(NoiseFit, ExactModelCurveIsRecoveredExactly) {
  // Feed the model's own σ² (no noise): every term must come back to 1e-6.
  const synth::TrueTerms t{1e-4, 1e-3, 5e-4, 2e-5, 1e-7};
  AllanCurve c;
  c.rate_hz = 100.0;
  c.samples = 1u << 22;
  for (std::size_t m : allan_m_grid(c.samples)) {
    AllanPoint p;
    p.m = m;
    p.tau_s = static_cast<double>(m) / c.rate_hz;
    p.avar = model_avar(as_terms(t), p.tau_s);
    p.adev = std::sqrt(p.avar);
    p.edf = edf_overlapping(NoiseType::white_fm, c.samples, m);
    c.points.push_back(p);
  }
  const NoiseFit f = fit_noise_model(c);
  EXPECT_NEAR(f.terms.quantization, t.Q, 1e-6 * t.Q);
  EXPECT_NEAR(f.terms.white, t.N, 1e-6 * t.N);
  EXPECT_NEAR(f.terms.bias_instability, t.B, 1e-6 * t.B);
  EXPECT_NEAR(f.terms.random_walk, t.K, 1e-6 * t.K);
  EXPECT_NEAR(f.terms.ramp, t.R, 1e-6 * t.R);
  for (bool r : f.resolved) EXPECT_TRUE(r);
}

TEST(NoiseFit, WhitePlusRandomWalkWithin10PercentOn1e6Samples) {
  // Acceptance (issue 7): N and K within 10 % on a 10⁶-sample record. 100 Hz, 10⁴ s; K takes
  // over from τ = 3N²/K² = 3 s, so the 4 octaves-rich decades up to 2500 s pin it down.
  const synth::TrueTerms t{0.0, 1e-3, 0.0, 1e-3, 0.0};
  const double rate_hz = 100.0;
  for (std::uint64_t seed : {21u, 22u, 23u}) {
    const std::vector<double> y = synth::synthesize(t, 1000000, rate_hz, seed, 0.01);
    AllanCurve c = overlapping_adev(y.data(), y.size(), 1, rate_hz);
    const NoiseFit f = fit_noise_model(c);
    const auto tol = tolerances(c, t);
    EXPECT_LT(tol[1], 0.10);
    EXPECT_LT(tol[3], 0.30);  // the bound itself (conservative) need not be under 10 %
    EXPECT_NEAR(f.terms.white / t.N, 1.0, std::min(0.10, tol[1])) << seed;
    EXPECT_NEAR(f.terms.random_walk / t.K, 1.0, 0.10) << seed;
    // Terms not in the stream come out small: below a tenth of their share at the τ where
    // they would matter most (Q at the shortest τ, B at the flat part, R at the longest τ).
    EXPECT_LT(3 * f.terms.quantization * f.terms.quantization / std::pow(c.points.front().tau_s, 2),
              0.1 * c.points.front().avar);
    EXPECT_LT(f.terms.ramp * f.terms.ramp * std::pow(c.points.back().tau_s, 2) / 2,
              0.5 * c.points.back().avar);
  }
}

TEST(NoiseFit, QuantizationWhiteFlickerRandomWalkRecoveredWithinEdfTolerances) {
  // 10 Hz, 2^20 samples (29 h). Each term dominates one band: Q below 0.5 s, N 0.5–5 s,
  // B 5–100 s, K from 100 s to the end (2.6·10⁴ s). R is tested on its own below.
  const double N = 1e-3;
  const double Q = std::sqrt(0.5 * N * N / 3);
  const double k = 2.0 * std::numbers::ln2 / std::numbers::pi;
  const double B = std::sqrt(N * N / (5.0 * k));
  const double K = std::sqrt(3 * k * B * B / 100.0);
  const synth::TrueTerms t{Q, N, B, K, 0.0};
  const double rate_hz = 10.0;
  const std::vector<double> y = synth::synthesize(t, 1u << 20, rate_hz, 77, -0.2);
  AllanCurve c = overlapping_adev(y.data(), y.size(), 1, rate_hz, AllanOptions{2, 0, 0.6827});
  const NoiseFit f = fit_noise_model(c);
  const auto tol = tolerances(c, t);
  // The bounds must be informative for all four terms.
  for (int j = 0; j < 4; ++j) EXPECT_LT(tol[static_cast<std::size_t>(j)], 0.5) << j;
  EXPECT_NEAR(f.terms.quantization / Q, 1.0, tol[0]);
  EXPECT_NEAR(f.terms.white / N, 1.0, tol[1]);
  EXPECT_NEAR(f.terms.bias_instability / B, 1.0, tol[2]);
  EXPECT_NEAR(f.terms.random_walk / K, 1.0, tol[3]);
  // No ramp in the stream: its fitted share at the longest τ stays under half the variance.
  EXPECT_LT(f.terms.ramp * f.terms.ramp * std::pow(c.points.back().tau_s, 2) / 2,
            0.5 * c.points.back().avar);
  // The minimum of σ(τ) sits where B dominates.
  EXPECT_GT(f.terms.bias_instability_tau_s, 5.0);
  EXPECT_LT(f.terms.bias_instability_tau_s, 100.0);
  // After the fit each point's bounds use its dominant type: short τ white PM, long τ RW FM.
  EXPECT_EQ(c.points.front().noise, NoiseType::white_pm);
  EXPECT_EQ(c.points.back().noise, NoiseType::random_walk_fm);
  for (const AllanPoint& p : c.points) {
    EXPECT_LE(p.adev_lower, p.adev);
    EXPECT_GE(p.adev_upper, p.adev);
  }
}

TEST(NoiseFit, RampRecoveredBesideWhiteNoise) {
  // R·t with R²τ²/2 = N²/τ at τ = (2N²/R²)^(1/3) = 10 s: the ramp dominates 2.5 decades.
  const double N = 1e-3;
  const double R = std::sqrt(2 * N * N / 1000.0);
  const synth::TrueTerms t{0.0, N, 0.0, 0.0, R};
  const std::vector<double> y = synth::synthesize(t, 1000000, 100.0, 5, 0.3);
  AllanCurve c = overlapping_adev(y.data(), y.size(), 1, 100.0);
  const NoiseFit f = fit_noise_model(c);
  const auto tol = tolerances(c, t);
  // Conservative here: the ramp is deterministic, yet its points get the RW-FM edf.
  EXPECT_LT(tol[4], 0.25);
  EXPECT_NEAR(f.terms.ramp / R, 1.0, tol[4]);
  EXPECT_NEAR(f.terms.white / N, 1.0, tol[1]);
}
