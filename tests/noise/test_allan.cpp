// Overlapping ADEV against an independent direct implementation, the streaming variant
// against the batch one, the χ² quantile against exact values, and the coverage of the
// confidence bounds by Monte Carlo.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "calibration/noise/allan.hpp"
#include "tests/noise/synthetic.hpp"

using namespace calstand::noise;

namespace {

// Direct definition, no cumulative sums: averages of m samples summed afresh for every k in
// long double, then σ² = ½⟨(ȳ_{k+m} − ȳ_k)²⟩ over all N − 2m + 1 overlapping pairs. O(N·m).
double direct_avar(const std::vector<double>& y, std::size_t m) {
  const std::size_t n = y.size();
  std::vector<long double> avg(n - m + 1);
  for (std::size_t k = 0; k + m <= n; ++k) {
    long double s = 0.0L;
    for (std::size_t i = 0; i < m; ++i) s += y[k + i];
    avg[k] = s / static_cast<long double>(m);
  }
  long double acc = 0.0L;
  const std::size_t terms = n - 2 * m + 1;
  for (std::size_t k = 0; k < terms; ++k) {
    const long double d = avg[k + m] - avg[k];
    acc += d * d;
  }
  return static_cast<double>(acc / (2.0L * static_cast<long double>(terms)));
}

}  // namespace

TEST(Allan, EqualsDirectOverlappingDefinitionTo1e9) {
  // A gyro-like stream with a large constant offset (Earth rate + bias ≫ noise) and a random
  // walk, so that cancellation in the cumulative sums would show if it were there.
  synth::TrueTerms t;
  t.N = 2e-3;
  t.K = 5e-4;
  t.Q = 1e-5;
  const double rate_hz = 200.0;
  const std::vector<double> y = synth::synthesize(t, 20000, rate_hz, 11, /*offset=*/0.37);
  for (int ppo : {1, 3}) {
    AllanOptions o;
    o.points_per_octave = ppo;
    const AllanCurve c = overlapping_adev(y.data(), y.size(), 1, rate_hz, o);
    ASSERT_GE(c.points.size(), 12u);
    EXPECT_EQ(c.points.back().m, allan_m_grid(y.size(), o).back());
    for (const AllanPoint& p : c.points) {
      const double ref = direct_avar(y, p.m);
      // 1e-9 relative on the deviation is the acceptance criterion; the expected rounding is
      // ~1e-13 (allan.hpp), so this leaves a wide margin and still catches any off-by-one in
      // the range of k or the number of terms (which shifts σ² by ~1/terms ≥ 1e-4).
      EXPECT_NEAR(p.adev, std::sqrt(ref), 1e-9 * std::sqrt(ref)) << "m=" << p.m;
      EXPECT_DOUBLE_EQ(p.tau_s, static_cast<double>(p.m) / rate_hz);
      EXPECT_EQ(p.terms, y.size() - 2 * p.m + 1);
    }
  }
}

TEST(Allan, StrideReadsOneColumnInPlace) {
  synth::TrueTerms t;
  t.N = 1e-2;
  const std::vector<double> y = synth::synthesize(t, 4096, 100.0, 3);
  std::vector<double> table(4096 * 7, -1e9);  // other columns: garbage that must not leak in
  for (std::size_t i = 0; i < y.size(); ++i) table[i * 7 + 4] = y[i];
  const AllanCurve a = overlapping_adev(y.data(), y.size(), 1, 100.0);
  const AllanCurve b = overlapping_adev(table.data() + 4, y.size(), 7, 100.0);
  ASSERT_EQ(a.points.size(), b.points.size());
  for (std::size_t i = 0; i < a.points.size(); ++i)
    EXPECT_EQ(a.points[i].avar, b.points[i].avar);
}

TEST(Allan, StreamingEqualsBatchForAnyChunking) {
  synth::TrueTerms t;
  t.N = 1e-3;
  t.K = 1e-4;
  const std::vector<double> y = synth::synthesize(t, 50000, 100.0, 5, 9.81);
  const AllanCurve batch = overlapping_adev(y.data(), y.size(), 1, 100.0);
  StreamingAllan s(100.0, 1u << 20);
  std::mt19937 rng(1);
  std::size_t at = 0;
  while (at < y.size()) {
    const std::size_t len = std::min<std::size_t>(y.size() - at, 1 + rng() % 3000);
    s.add(y.data() + at, len);
    at += len;
  }
  const AllanCurve stream = s.curve();
  ASSERT_EQ(stream.points.size(), batch.points.size());
  for (std::size_t i = 0; i < batch.points.size(); ++i) {
    EXPECT_EQ(stream.points[i].m, batch.points[i].m);
    // Different offsets (first-chunk mean vs full mean) change only rounding: ~1e-13.
    EXPECT_NEAR(stream.points[i].adev, batch.points[i].adev, 1e-10 * batch.points[i].adev);
    EXPECT_DOUBLE_EQ(stream.points[i].edf, batch.points[i].edf);
  }
  // A small max_m keeps memory bounded and drops only the larger τ.
  StreamingAllan small(100.0, 64);
  small.add(y.data(), y.size());
  const AllanCurve sc = small.curve();
  ASSERT_EQ(sc.points.back().m, 64u);
  for (std::size_t i = 0; i < sc.points.size(); ++i)
    EXPECT_NEAR(sc.points[i].adev, batch.points[i].adev, 1e-10 * batch.points[i].adev);
}

TEST(Allan, RejectsBadInput) {
  const std::vector<double> y = {1.0, 2.0, NAN, 4.0, 5.0, 6.0, 7.0, 8.0};
  EXPECT_THROW(overlapping_adev(y.data(), y.size(), 1, 100.0), std::invalid_argument);
  EXPECT_THROW(overlapping_adev(y.data(), 2, 1, 0.0), std::invalid_argument);
  EXPECT_THROW(StreamingAllan(-1.0, 8), std::invalid_argument);
  // Too short for any τ (m ≤ N/4): an empty curve, not a crash.
  EXPECT_TRUE(overlapping_adev(y.data(), 2, 1, 100.0).points.empty());
}

TEST(Allan, Chi2QuantileMatchesClosedFormsAndTables) {
  // ν = 2: P(χ² ≤ x) = 1 − e^{−x/2} exactly.
  for (double p : {0.01, 0.1585, 0.5, 0.8415, 0.99})
    EXPECT_NEAR(chi2_quantile(p, 2.0), -2.0 * std::log1p(-p), 1e-10);
  // Table values (Abramowitz & Stegun 26.8), 4–5 significant digits as printed.
  EXPECT_NEAR(chi2_quantile(0.975, 1.0), 5.02389, 1e-4);
  EXPECT_NEAR(chi2_quantile(0.025, 10.0), 3.24697, 1e-4);
  EXPECT_NEAR(chi2_quantile(0.95, 100.0), 124.342, 1e-2);
  EXPECT_GT(chi2_quantile(0.05, 0.5), 0.0);
}

TEST(Allan, EdfLimitsFollowTheirDefinitions) {
  // White FM, m = 1, N ≫ 1: edf → (3N/2 − 2)·4/9 ≈ 2N/3.
  EXPECT_NEAR(edf_overlapping(NoiseType::white_fm, 1000000, 1) / (2.0e6 / 3.0), 1.0, 1e-4);
  // RW FM, m ≪ N: edf → N/m.
  EXPECT_NEAR(edf_overlapping(NoiseType::random_walk_fm, 1000000, 100) / 1e4, 1.0, 1e-3);
  // Degrees of freedom fall as τ grows, for every type.
  for (NoiseType t : {NoiseType::white_pm, NoiseType::flicker_pm, NoiseType::white_fm,
                      NoiseType::flicker_fm, NoiseType::random_walk_fm})
    EXPECT_GT(edf_overlapping(t, 100000, 16), edf_overlapping(t, 100000, 1024));
}

TEST(Allan, OneSigmaBoundsCoverTheTruthAbout68PercentOfTheTime) {
  // 400 independent white-noise records; at each of three τ the true σ = N/√τ should lie in
  // [lower, upper] with probability 0.6827. The count is binomial: sd = √(400·0.68·0.32) ≈ 9.3,
  // so ±4 sd = ±37 of 273 expected. This checks the white-FM edf and the χ² quantiles together.
  const double rate_hz = 100.0, N = 1e-3;
  synth::TrueTerms t;
  t.N = N;
  const std::size_t ms[] = {1, 16, 128};
  int inside[3] = {0, 0, 0};
  for (int r = 0; r < 400; ++r) {
    const std::vector<double> y = synth::synthesize(t, 2048, rate_hz, 1000 + r);
    const AllanCurve c = overlapping_adev(y.data(), y.size(), 1, rate_hz);
    for (int j = 0; j < 3; ++j)
      for (const AllanPoint& p : c.points)
        if (p.m == ms[j]) {
          const double truth = N / std::sqrt(p.tau_s);
          if (p.adev_lower <= truth && truth <= p.adev_upper) ++inside[j];
        }
  }
  for (int j = 0; j < 3; ++j) EXPECT_NEAR(inside[j], 273, 37) << "m=" << ms[j];
}
