#pragma once
// Overlapping Allan deviation of one IMU channel (docs/noise-and-ekf.md; IEEE Std 952 Annex C),
// with confidence bounds from the equivalent degrees of freedom, in memory or streaming.
//
// Input: rate samples y_i (gyro rad/s, accelerometer m/s²) at rate_hz, τ0 = 1/rate_hz. With the
// "phase" θ_k = τ0 Σ_{i<k} y_i (k = 0 … N, the integrated angle or velocity):
//
//   σ²(τ = m τ0) = Σ_{k=0}^{N−2m} (θ_{k+2m} − 2θ_{k+m} + θ_k)² / (2 τ² (N − 2m + 1))
//
// — every overlapping pair of adjacent m-sample averages, O(N) per τ from the cumulative sums.
//
// τ grid: m = round(2^(j/points_per_octave)), duplicates dropped, up to m ≤ N/4 (beyond that
// fewer than two independent pairs remain and the point says little). points_per_octave = 1
// gives the classic octave grid m = 1, 2, 4, …; on that grid θ_{k+2m} of one τ is θ_{k+m'} of
// the next, which the blocked loop exploits (see allan.cpp).
//
// Numerics: an offset — the mean of the first 2^16 samples — is removed before summing (σ² is
// exactly invariant to a constant offset, since the second difference kills a linear θ; the
// first samples' mean is within noise of the full mean and costs no extra pass), the running
// sum is carried to ~2^-106 (a compensated double sum; long double in StreamingAllan) and stored
// as double. Each stored θ_k then carries a rounding error ≤ ε|θ_k|, and the relative error of
// a second difference is ~ε·|θ|/|Δ²θ| ~ ε·√(N/m) ≈ 1e-16·3e3 for a white 10⁷-sample record —
// far below statistics. Without the mean removal an accelerometer reading 9.8 m/s² would make
// |θ| ~ 10⁷·g·τ0 and lose ~7 digits to cancellation. Squares are summed in blocks of at most
// 2048 terms in double and the block sums in long double, so the summation error stays ~2048·ε
// instead of N·ε.
//
// Confidence: σ²·edf/σ̂² is taken as χ²(edf); the bounds of a two-sided interval of probability
// `confidence` (default 0.6827, the ±1σ convention of NIST SP 1065) are
// σ̂·√(edf/χ²_{(1+c)/2}) and σ̂·√(edf/χ²_{(1−c)/2}). edf for the overlapping estimator follows
// the closed forms of NIST SP 1065 Table 5 (Howe, Allan & Barnes 1981) for the noise type
// dominating at that τ. overlapping_adev() uses white FM (the IMU's white-noise term, which
// dominates short τ); the noise fit re-assigns each point the type of its dominant fitted term
// and recomputes the bounds (set_confidence()).

#include <cstddef>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

namespace calstand::noise {

// Power-law noise types of frequency-stability analysis, with the IEEE 952 terms they carry:
// white PM ↔ quantization Q, white FM ↔ white noise N (angle/velocity random walk),
// flicker FM ↔ bias instability B, random-walk FM ↔ rate random walk K. The rate ramp R has
// no power law; its points are treated as random-walk FM (the nearest, slightly optimistic).
enum class NoiseType { white_pm, flicker_pm, white_fm, flicker_fm, random_walk_fm };

struct AllanOptions {
  int points_per_octave = 1;  // 1: m = 1, 2, 4, …; 4: quarter-octave grid (≈4× the work)
  std::size_t max_m = 0;      // 0: up to N/4; else also capped at N/4
  double confidence = 0.682689492137086;  // two-sided probability of [adev_lower, adev_upper]
  std::size_t columns_per_pass = 0;  // overlapping_adev_columns: columns summed per pass, 0 = all
  std::size_t threads = 0;           // overlapping_adev_columns: workers per pass, 0 = one per core
};

struct AllanPoint {
  std::size_t m = 0;                      // samples per average
  double tau_s = 0.0;                     // m / rate_hz
  double avar = 0.0;                      // σ²(τ), unit²
  double adev = 0.0;                      // σ(τ), unit (rad/s or m/s²)
  std::size_t terms = 0;                  // N − 2m + 1 overlapping differences summed
  NoiseType noise = NoiseType::white_fm;  // type the edf was computed for
  double edf = 0.0;                       // equivalent degrees of freedom of avar
  double adev_lower = 0.0;                // confidence bounds of adev
  double adev_upper = 0.0;
};

struct AllanCurve {
  double rate_hz = 0.0;
  std::size_t samples = 0;         // N rate samples
  std::vector<AllanPoint> points;  // increasing τ
};

// The m values of the τ grid for n samples (see the header comment).
std::vector<std::size_t> allan_m_grid(std::size_t n_samples, const AllanOptions& options = {});

// A NaN or infinity in the input, or a sum of finite samples that overflows the largest double:
// where it is, so that a tool can name the file's row/column.
struct NonFiniteSample : std::invalid_argument {
  NonFiniteSample(std::size_t row_, std::size_t column_,
                  const std::string& what = "sample is not finite")
      : std::invalid_argument("row " + std::to_string(row_) + ": " + what),
        row(row_),
        column(column_) {}
  std::size_t row, column;
};

// Overlapping ADEV of y[0], y[stride], …, y[(n−1)·stride] (stride lets a caller pass one
// column of an (N, 7) row-major array in place). Throws std::invalid_argument when
// rate_hz ≤ 0, NonFiniteSample when a sample is not finite.
AllanCurve overlapping_adev(const double* y, std::size_t n, std::size_t stride, double rate_hz,
                            const AllanOptions& options = {});

// The same for several columns of one row-major table (rows × row_stride doubles): the
// raw-samples file, t plus six channels. Columns are taken options.columns_per_pass at a
// time (0: all at once, at most 6). A pass reads the table once, in row order, and keeps
// each column's cumulative sums in a ring of 2·m_max + a few blocks (8 bytes a slot, ~0.4 of
// a column for the octave grid), not the whole record: the blocked sums of a column follow
// the reading, block by block. options.threads threads (0: one per core; std::thread) run a
// pass: each reads the next rows while the reading is less than 2^18 rows ahead of
// the sums, else sums whichever column has a block ready, or reads when the rings have room.
// A column's small m (2m ≤ 2^18) are summed right behind the reading, its larger m once
// 2·m_max rows are in. Every column's curve is the same, bit for bit, whatever the threads and
// passes, and the same as over whole-record arrays up to the rounding of θ: each m of a column
// is summed block by block, in block order, by one thread at a time. During every pass
// on_rows_done(r, last_pass) is called once rows [0, r) have been read — from one of the pass'
// threads, one call at a time; with last_pass true they will not be read again, so a caller holding
// the table in a memory map can drop those pages (MappedNpy::release_rows). An exception from it,
// or NonFiniteSample, stops the pass and is rethrown to the caller.
std::vector<AllanCurve> overlapping_adev_columns(
    const double* table, std::size_t rows, std::size_t row_stride,
    const std::vector<std::size_t>& columns, double rate_hz, const AllanOptions& options = {},
    const std::function<void(std::size_t, bool)>& on_rows_done = {});

// Rows [first, first + count) of a row-major table (count · row_stride doubles), valid until
// the next call; count ≤ 2^16. Called by one thread at a time, in row order: first the rows
// the offsets are taken from, then every pass from row 0 to the end. Exceptions propagate as
// from on_rows_done.
using RowReader = std::function<const double*(std::size_t first, std::size_t count)>;

// The same over a table that is read a chunk at a time (a file read sequentially with pread
// into one buffer, formats::NpyFileRows: standcal allan), or whose rows a caller checks or
// releases as they go.
std::vector<AllanCurve> overlapping_adev_columns(
    const RowReader& read, std::size_t rows, std::size_t row_stride,
    const std::vector<std::size_t>& columns, double rate_hz, const AllanOptions& options = {},
    const std::function<void(std::size_t, bool)>& on_rows_done = {});

// Equivalent degrees of freedom of the overlapping Allan variance at averaging factor m for
// n rate samples (n + 1 phase points), NIST SP 1065 Table 5. Always ≥ 1e-3 (never 0).
double edf_overlapping(NoiseType noise, std::size_t n_samples, std::size_t m);

// Recomputes edf and bounds of every point with the given per-point noise type.
void set_confidence(AllanCurve& curve, const std::vector<NoiseType>& noise, double confidence);

// Quantile x with P(χ²_ν ≤ x) = p, for 0 < p < 1, ν > 0 (Boost.Math; double accuracy at any ν,
// and at least the smallest normal double, so that a bound stays finite).
double chi2_quantile(double p, double nu);

// The same estimator for recordings that do not fit in memory: feed samples in chunks of any
// size, read the curve at the end (or at any time). Memory is O(max_m): a ring of the last
// 2·max_m + 1 phase values. The mean cannot be known in advance, so the offset removed is the
// mean of the first chunk (or of the first 2^16 samples if the first chunk is larger);
// σ² is invariant to it, only the rounding improves. The phase is carried in long double.
// Results equal overlapping_adev() on the concatenated samples to rounding (~1e-12 relative),
// for the m of its grid that are ≤ max_m and ≤ N/4.
class StreamingAllan {
 public:
  StreamingAllan(double rate_hz, std::size_t max_m, const AllanOptions& options = {});

  void add(const double* y, std::size_t n, std::size_t stride = 1);
  std::size_t samples() const { return n_; }
  AllanCurve curve() const;

 private:
  double rate_hz_;
  AllanOptions options_;
  std::vector<std::size_t> m_;       // grid up to max_m
  std::vector<long double> sum_sq_;  // Σ d² per m (in sample units, d = Δ²S)
  std::vector<long double> ring_;    // S_k for the last ring_.size() k
  std::size_t mask_ = 0;
  std::size_t n_ = 0;     // samples seen
  long double s_ = 0.0L;  // S_n = Σ_{i<n} (y_i − offset)
  bool have_offset_ = false;
  double offset_ = 0.0;
};

}  // namespace calstand::noise
