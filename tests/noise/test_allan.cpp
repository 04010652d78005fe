// Overlapping ADEV against an independent direct implementation, the streaming variant
// against the batch one, the χ² quantile against exact values, and the coverage of the
// confidence bounds by Monte Carlo.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>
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
  for (std::size_t i = 0; i < a.points.size(); ++i) EXPECT_EQ(a.points[i].avar, b.points[i].avar);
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

namespace {

// The estimator over whole-record arrays, written out plainly as it stood before the rings
// and threads (allan.hpp: offset = mean of the first 2^16 samples, θ carried in long double
// and stored as double, blocks of 2048 k with all m per block summed in double, block sums in
// long double) — the reference the threaded ring pass must match. The pass carries θ as a
// compensated double sum instead; both round the exact sum to double within an ulp, so the
// curves agree far inside 1e-12 (10⁷ samples: 1e-13), not bit for bit.
std::vector<double> whole_record_avar(const std::vector<double>& table, std::size_t rows,
                                      std::size_t col, const std::vector<std::size_t>& grid,
                                      std::size_t stride = 7) {
  const std::size_t head = std::min<std::size_t>(rows, 1u << 16);
  long double offset = 0.0L;
  for (std::size_t i = 0; i < head; ++i) offset += table[i * stride + col];
  const double off = static_cast<double>(offset / static_cast<long double>(head));
  std::vector<double> th(rows + 1, 0.0);
  long double s = 0.0L;
  for (std::size_t i = 0; i < rows; ++i) {
    s += table[i * stride + col] - off;
    th[i + 1] = static_cast<double>(s);
  }
  std::vector<long double> sum(grid.size(), 0.0L);
  for (std::size_t k0 = 0; k0 < rows + 1 - 2 * grid.front(); k0 += 2048)
    for (std::size_t i = 0; i < grid.size(); ++i) {
      const std::size_t m = grid[i], k_end = rows + 1 - 2 * m;
      if (k0 >= k_end) break;
      double acc[8] = {0, 0, 0, 0, 0, 0, 0, 0};
      const std::size_t n = std::min(k0 + 2048, k_end) - k0;
      std::size_t k = 0;
      for (; k + 8 <= n; k += 8)
        for (std::size_t j = 0; j < 8; ++j) {
          const std::size_t q = k0 + k + j;
          const double d = th[q + 2 * m] - 2.0 * th[q + m] + th[q];
          acc[j] += d * d;
        }
      for (; k < n; ++k) {
        const std::size_t q = k0 + k;
        const double d = th[q + 2 * m] - 2.0 * th[q + m] + th[q];
        acc[0] += d * d;
      }
      sum[i] += ((acc[0] + acc[1]) + (acc[2] + acc[3])) + ((acc[4] + acc[5]) + (acc[6] + acc[7]));
    }
  std::vector<double> avar;
  for (std::size_t i = 0; i < grid.size(); ++i) {
    const long double md = static_cast<long double>(grid[i]);
    avar.push_back(static_cast<double>(
        sum[i] / (2.0L * md * md * static_cast<long double>(rows + 1 - 2 * grid[i]))));
  }
  return avar;
}

}  // namespace

// Six channels of an (N, 7) table with rings that wrap many times (300,000 rows: m_max =
// 65,536, a ring of ~137,000 slots) on 1, 2 and 3 threads and in 1, 2 and 6 passes: every
// curve equals the whole-record reference (the same terms in the same order, θ rounded
// within an ulp of the same sum), and every threading equals every other exactly. FMA
// contraction in the vectorised clones may differ from the reference's by an ulp a term:
// 1e-12 relative covers that, not a wrong term.
TEST(Allan, ThreadedRingPassEqualsWholeRecordLoop) {
  const std::size_t rows = 300000;
  std::vector<double> table(rows * 7);
  for (std::size_t c = 1; c < 7; ++c) {
    synth::TrueTerms t;
    t.N = 1e-3 * static_cast<double>(c);
    t.K = 1e-4;
    const std::vector<double> y = synth::synthesize(t, rows, 1000.0, 20 + c, c == 3 ? 9.81 : 0.0);
    for (std::size_t i = 0; i < rows; ++i) table[i * 7 + c] = y[i];
  }
  for (std::size_t i = 0; i < rows; ++i) table[i * 7] = static_cast<double>(i) * 1e-3;
  const std::vector<std::size_t> grid = allan_m_grid(rows);
  std::vector<std::vector<double>> ref;
  for (std::size_t c = 1; c < 7; ++c) ref.push_back(whole_record_avar(table, rows, c, grid));
  std::vector<AllanCurve> first;
  for (std::size_t threads : {1u, 2u, 3u})
    for (std::size_t per_pass : {6u, 2u, 1u}) {
      AllanOptions o;
      o.threads = threads;
      o.columns_per_pass = per_pass;
      std::size_t calls = 0, ends = 0, last = 0;
      const auto curves = overlapping_adev_columns(
          table.data(), rows, 7, {1, 2, 3, 4, 5, 6}, 1000.0, o, [&](std::size_t r, bool) {
            EXPECT_GT(r, last);  // rows done only grow within a pass…
            ends += r == rows;
            last = r == rows ? 0 : r;  // …and start again with the next
            ++calls;
          });
      EXPECT_EQ(ends, 6 / per_pass);  // every pass ends with all rows read
      EXPECT_GE(calls, 4 * ends);     // and reports on the way (every 65,536 rows or so)
      ASSERT_EQ(curves.size(), 6u);
      for (std::size_t c = 0; c < 6; ++c) {
        ASSERT_EQ(curves[c].points.size(), grid.size());
        for (std::size_t i = 0; i < grid.size(); ++i)
          EXPECT_NEAR(curves[c].points[i].avar, ref[c][i], 1e-12 * ref[c][i])
              << "threads " << threads << " per pass " << per_pass << " column " << c + 1 << " m "
              << grid[i];
      }
      if (first.empty()) first = curves;
      for (std::size_t c = 0; c < 6; ++c)
        for (std::size_t i = 0; i < grid.size(); ++i)
          EXPECT_EQ(curves[c].points[i].avar, first[c].points[i].avar);
    }
}

// A record long enough for m whose 2m exceeds the near front's span (2^18 rows, allan.cpp):
// 2^20 + 3,000 rows give m up to 2^18, summed by a second front that starts only when
// 2^19 rows are in, while the near front follows the reader. Both fronts, on one and two
// threads, equal the whole-record reference.
TEST(Allan, NearAndFarFrontsEqualWholeRecordLoop) {
  const std::size_t rows = (std::size_t{1} << 20) + 3000, stride = 3;
  std::vector<double> table(rows * stride);
  for (std::size_t c = 1; c < stride; ++c) {
    synth::TrueTerms t;
    t.N = 1e-3;
    t.K = 1e-4 * static_cast<double>(c);
    const std::vector<double> y = synth::synthesize(t, rows, 1000.0, 40 + c, c == 2 ? 9.81 : 0.0);
    for (std::size_t i = 0; i < rows; ++i) table[i * stride + c] = y[i];
  }
  const std::vector<std::size_t> grid = allan_m_grid(rows);
  ASSERT_EQ(grid.back(), std::size_t{1} << 18);
  for (std::size_t threads : {1u, 2u}) {
    AllanOptions o;
    o.threads = threads;
    const auto curves = overlapping_adev_columns(table.data(), rows, stride, {1, 2}, 1000.0, o);
    for (std::size_t c = 0; c < 2; ++c) {
      const std::vector<double> ref = whole_record_avar(table, rows, c + 1, grid, stride);
      ASSERT_EQ(curves[c].points.size(), grid.size());
      for (std::size_t i = 0; i < grid.size(); ++i)
        EXPECT_NEAR(curves[c].points[i].avar, ref[i], 1e-12 * ref[i])
            << "threads " << threads << " column " << c + 1 << " m " << grid[i];
    }
  }
}

// The RowReader form (standcal allan: a memory map whose rows it checks and releases as they
// go) asks for the rows in order, at most 2^16 at a time, uses a request's rows only until the
// next one (here each lands in one scratch buffer that the next overwrites) and gives the
// same curves, bit for bit, as the table in memory.
TEST(Allan, RowReaderUsesEachRequestOnlyUntilTheNext) {
  const std::size_t rows = 200000;
  std::vector<double> table(rows * 7);
  std::mt19937_64 rng(5);
  std::normal_distribution<double> g(0.0, 1e-2);
  for (std::size_t i = 0; i < rows; ++i) {
    table[i * 7] = static_cast<double>(i) * 1e-3;
    for (std::size_t c = 1; c < 7; ++c) table[i * 7 + c] = g(rng) + (c == 3 ? 9.81 : 0.0);
  }
  AllanOptions o;
  o.threads = 2;
  const auto in_memory =
      overlapping_adev_columns(table.data(), rows, 7, {1, 2, 3, 4, 5, 6}, 1000.0, o);
  std::vector<double> scratch;
  std::size_t next = 0, requests = 0;
  const RowReader reader = [&](std::size_t first, std::size_t count) {
    EXPECT_LE(count, std::size_t{1} << 16);
    EXPECT_TRUE(first == next || first == 0) << first;  // in order; a pass starts at row 0
    next = first + count;
    ++requests;
    scratch.assign(table.begin() + static_cast<std::ptrdiff_t>(first * 7),
                   table.begin() + static_cast<std::ptrdiff_t>((first + count) * 7));
    return static_cast<const double*>(scratch.data());
  };
  const auto streamed = overlapping_adev_columns(reader, rows, 7, {1, 2, 3, 4, 5, 6}, 1000.0, o);
  EXPECT_EQ(next, rows);
  EXPECT_GT(requests, 2u);
  ASSERT_EQ(streamed.size(), in_memory.size());
  for (std::size_t c = 0; c < streamed.size(); ++c) {
    ASSERT_EQ(streamed[c].points.size(), in_memory[c].points.size());
    for (std::size_t i = 0; i < streamed[c].points.size(); ++i)
      EXPECT_EQ(streamed[c].points[i].avar, in_memory[c].points[i].avar) << c << " " << i;
  }
}

// A non-finite sample found by whichever thread reads it stops the pass with its row and
// column, and so does an exception from on_rows_done; no thread is left behind.
TEST(Allan, ThreadedPassStopsOnErrors) {
  const std::size_t rows = 200000;
  std::vector<double> table(rows * 7, 0.5);
  table[150000 * 7 + 4] = NAN;
  AllanOptions o;
  o.threads = 2;
  try {
    overlapping_adev_columns(table.data(), rows, 7, {1, 2, 3, 4, 5, 6}, 100.0, o);
    FAIL() << "no NonFiniteSample";
  } catch (const NonFiniteSample& e) {
    EXPECT_EQ(e.row, 150000u);
    EXPECT_EQ(e.column, 4u);
  }
  table[150000 * 7 + 4] = 0.5;
  EXPECT_THROW(overlapping_adev_columns(table.data(), rows, 7, {1, 2}, 100.0, o,
                                        [](std::size_t r, bool) {
                                          if (r > 100000) throw std::runtime_error("stop");
                                        }),
               std::runtime_error);
}

// Finite samples whose running sum passes the largest double (10^308 after 2^16 zeros) are
// refused where the sum overflows, not turned into an infinite θ and a NaN curve.
TEST(Allan, OverflowingRunningSumIsLocated) {
  const std::size_t rows = 100000;
  std::vector<double> table(rows * 2, 0.0);
  for (std::size_t i = 1u << 16; i < rows; ++i) table[i * 2 + 1] = 1e308;
  try {
    overlapping_adev_columns(table.data(), rows, 2, {1}, 100.0);
    FAIL() << "no NonFiniteSample";
  } catch (const NonFiniteSample& e) {
    EXPECT_EQ(e.row, (1u << 16) + 1);
    EXPECT_EQ(e.column, 1u);
    EXPECT_NE(std::string(e.what()).find("overflows"), std::string::npos) << e.what();
  }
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

// The edf of the first τ of a long record are ~ N: ν up to 1.5·10⁷ for 10⁷ samples. Truth
// constructed independently: for even ν, P(χ²_ν ≤ x) = P(Poisson(x/2) ≥ ν/2), summed in long
// double from j = ν/2 up until a term is below 1e-25 of the sum.
// The sum's own error is that of lgammal at ~10⁸ (≈ 1e-19 relative, ~1e-11 in the exponent):
// 1e-9 in probability is far above it. At ν = 1.5·10⁷, a quantile off by 1e-9 relative moves
// P by ~1e-6, so the tolerance checks x to ~1e-12.
TEST(Allan, Chi2QuantileHoldsAtTheEdfOfLongRecords) {
  for (double nu : {2.0e6, 1.5e7, 3.0e7})
    for (double p : {0.025, 0.158655, 0.841345, 0.975}) {
      const long double lambda = chi2_quantile(p, nu) / 2.0L;
      const long double j0 = nu / 2.0L;
      long double term = std::exp(j0 * std::log(lambda) - lambda - std::lgamma(j0 + 1.0L));
      long double upper_tail = 0.0L;
      for (long double j = j0; term > 1e-25L * (upper_tail + term); j += 1.0L) {
        upper_tail += term;
        term *= lambda / (j + 1.0L);
      }
      EXPECT_NEAR(static_cast<double>(upper_tail), p, 1e-9) << "nu " << nu << ", p " << p;
    }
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
