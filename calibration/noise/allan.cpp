// Overlapping Allan variance from cumulative sums; see allan.hpp for the estimator and numerics.
#include "calibration/noise/allan.hpp"

#if defined(__linux__)
#include <sys/mman.h>
#endif

#include <algorithm>
#include <array>
#include <atomic>
#include <boost/math/distributions/chi_squared.hpp>
#include <cmath>
#include <cstdint>
#include <exception>
#include <limits>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>

namespace calstand::noise {
namespace {

// Squares are summed in double within blocks of this many k, block sums in long double.
// 2048 doubles of θ per stream = 16 KB: the base stream and the (up to) two offset streams of
// one m stay in L1/L2 while the loop walks the m of the grid for this block of k, and the
// θ_{k+2m} block of one octave is the θ_{k+m'} block of the next, still cached.
constexpr std::size_t kBlock = 2048;

// The largest span 2m of the near front (ChannelSums): 2^18 rows, 2 MB of a channel's θ.
constexpr std::size_t kNearSpanRows = 1u << 18;

// Rows whose mean is the offset removed before summing (see allan.hpp).
constexpr std::size_t kOffsetRows = 1u << 16;

// Columns summed in one read of the table (their running sums in registers, accumulate).
constexpr std::size_t kMaxColumnsPerPass = 6;

// Ring slots beyond the 2 m_max a block reads ahead: one block being summed, one being read,
// one of slack (see PhaseRing).
constexpr std::size_t kRingBlocks = 3;

// And rows of slack (at most m_max), so that the reader can run ahead and a thread then sums one
// channel for a long run of blocks before it turns to the next: the θ a block reads far ahead is
// still in the cache from the blocks before only while few channels share it. Slack cut the
// sums' user time by ~20 % for 10⁷ samples; with the near front (ChannelSums) 2^19 rows (4 MB
// a channel) are as fast as 2^20 and 24 MB less fresh memory (docs/performance.md).
constexpr std::size_t kRingSlackRows = 1u << 19;

// The backlog of summable rows the reader keeps ahead of the slowest channel's sums, within
// the slack (run_thread).
constexpr std::size_t kLeadRows = kRingSlackRows / 2;

// Rows read in one go: long enough runs for the prefetchers, short against the ring; read in
// stretches that stay in L2 (230 KB of the table) while their columns are taken in turn.
constexpr std::size_t kReadRows = 1u << 15;
constexpr std::size_t kStretchRows = 1u << 12;

// Ring slots an idle thread faults in at a time (2 MB of each ring).
constexpr std::size_t kPopulateSlots = (2u << 20) / sizeof(double);

// Rows between two on_rows_done calls.
constexpr std::size_t kProgressRows = 1u << 16;

std::size_t max_m_for(std::size_t n, const AllanOptions& options) {
  std::size_t cap = n / 4;
  if (options.max_m != 0) cap = std::min(cap, options.max_m);
  return cap;
}

// Σ_{k<n} (c[k] − 2b[k] + a[k])² with a = θ_{k0…}, b = θ_{k0+m…}, c = θ_{k0+2m…}: one block of
// the sum for one m. Eight independent accumulators so that the adds of consecutive k
// overlap in the pipeline and map onto SIMD lanes (no -ffast-math needed to reassociate).
// This loop is nearly all of the sums' time, so it is built for AVX2/FMA and AVX-512 as well
// and picked at load time (GCC target_clones, an ifunc); the clones sum the same terms in the
// same order up to FMA contraction, ~1 ulp a term. (Four times as many accumulators were
// measured no faster: for 10⁷ samples the loop waits for memory, 3.7·10⁹ terms/s, not for
// its adds.)
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__)
__attribute__((target_clones("avx512f", "avx2", "default")))
#endif
double
block_sum(const double* a, const double* b, const double* c, std::size_t n) {
  double acc[8] = {0, 0, 0, 0, 0, 0, 0, 0};
  std::size_t k = 0;
  for (; k + 8 <= n; k += 8) {
    // This stream one block on, which this m reads next: the 23 streams a block walks (one
    // new θ_{k+2m} per m) are more than the hardware prefetchers follow, so each m's stream
    // would start cold in the next block (a profile of one thread on 10⁷ samples: 0.50 s → 0.44 s
    // in this loop).
    __builtin_prefetch(c + k + kBlock);
    for (std::size_t j = 0; j < 8; ++j) {
      const double d = c[k + j] - 2.0 * b[k + j] + a[k + j];
      acc[j] += d * d;
    }
  }
  for (; k < n; ++k) {
    const double d = c[k] - 2.0 * b[k] + a[k];
    acc[0] += d * d;
  }
  return ((acc[0] + acc[1]) + (acc[2] + acc[3])) + ((acc[4] + acc[5]) + (acc[6] + acc[7]));
}

// An uninitialised array for the cumulative sums. 10⁷ rows are 80 MB a channel; with 4 KB
// pages that is 20 000 page faults a channel, a third of `standcal allan`'s time. Where the
// kernel offers transparent huge pages on request (Linux, THP "madvise"), ask for them before
// the first write — a hint only: results do not depend on it and nothing is read or written.
std::unique_ptr<double[]> phase_buffer(std::size_t n) {
  std::unique_ptr<double[]> p(new double[n]);  // default-initialised: pages not touched yet
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  constexpr std::uintptr_t kHuge = 2u << 20;
  const auto begin = reinterpret_cast<std::uintptr_t>(p.get());
  const std::uintptr_t end = begin + n * sizeof(double);
  const std::uintptr_t a = (begin + kHuge - 1) / kHuge * kHuge;
  const std::uintptr_t b = end / kHuge * kHuge;
  // madvise takes the page-aligned address computed as an integer.
  // NOLINTNEXTLINE(performance-no-int-to-ptr)
  if (b > a) ::madvise(reinterpret_cast<void*>(a), b - a, MADV_HUGEPAGE);
#endif
  return p;
}

void check_rate(double rate_hz) {
  if (!(rate_hz > 0.0) || !std::isfinite(rate_hz))
    throw std::invalid_argument("Allan variance: rate_hz must be positive and finite, got " +
                                std::to_string(rate_hz));
}

}  // namespace

std::vector<std::size_t> allan_m_grid(std::size_t n_samples, const AllanOptions& options) {
  std::vector<std::size_t> out;
  const std::size_t cap = max_m_for(n_samples, options);
  const int ppo = std::max(1, options.points_per_octave);
  for (int j = 0;; ++j) {
    const double mf = std::round(std::exp2(static_cast<double>(j) / ppo));
    if (mf > static_cast<double>(cap)) break;
    const auto m = static_cast<std::size_t>(mf);
    if (out.empty() || m != out.back()) out.push_back(m);
  }
  return out;
}

AllanCurve overlapping_adev(const double* y, std::size_t n, std::size_t stride, double rate_hz,
                            const AllanOptions& options) {
  std::vector<AllanCurve> curves = overlapping_adev_columns(y, n, stride, {0}, rate_hz, options);
  return std::move(curves.front());
}

namespace {

// One channel's cumulative sums θ_j in a ring of R slots (θ_j at j mod R) with an overhang of
// kBlock slots mirroring the first ones, so that any kBlock consecutive θ read from any start
// are contiguous. The blocked sums read θ_k … θ_{k+kBlock+2m}: the ring needs to hold only
// 2 m_max + a few blocks of the most recent θ, not the whole record (kRingBlocks).
class PhaseRing {
 public:
  explicit PhaseRing(std::size_t slots) : slots_(slots), data_(phase_buffer(slots + kBlock)) {}
  std::size_t slots() const { return slots_; }
  // Slot of θ_j; the next θ's slot is next(slot).
  std::size_t slot(std::size_t j) const { return j % slots_; }
  std::size_t next(std::size_t at) const { return at + 1 == slots_ ? 0 : at + 1; }
  void put_at(std::size_t at, double theta) {
    data_[at] = theta;
    if (at < kBlock) data_[slots_ + at] = theta;
  }
  const double* from(std::size_t j) const { return data_.get() + j % slots_; }
  double* data() { return data_.get(); }
  // Faults in slots [from, to) ahead of the reader (their content is untouched): the kernel's
  // zeroing of fresh pages then happens on an otherwise idle thread (a hint only).
  void populate(std::size_t from, std::size_t to) {
#if defined(__linux__) && defined(MADV_POPULATE_WRITE)
    const auto page = static_cast<std::uintptr_t>(4096);
    const auto a = (reinterpret_cast<std::uintptr_t>(data_.get() + from) + page - 1) / page * page;
    const auto b =
        reinterpret_cast<std::uintptr_t>(data_.get() + std::min(to, slots_)) / page * page;
    // madvise takes the page-aligned address computed as an integer.
    // NOLINTNEXTLINE(performance-no-int-to-ptr)
    if (b > a) ::madvise(reinterpret_cast<void*>(a), b - a, MADV_POPULATE_WRITE);
#else
    (void)from, (void)to;
#endif
  }

 private:
  std::size_t slots_;
  std::unique_ptr<double[]> data_;
};

// The blocked sums of one channel as the ring fills: Σ over k of the squared second
// differences for every m of the grid, k in blocks of kBlock with all m of a front per block
// (see kBlock), blocks in k order — for each m the same terms in the same order as over a
// whole-record array. A front's block is summed once the ring holds what its largest m reads,
// θ up to k0 + kBlock − 1 + 2m. The m whose 2m spans at most kNearSpanRows are one front and
// the larger m another: the near front can start once ~5 % of the file is read, where one
// front for all m waited for 2 m_max rows (42 % of a 10⁷ record) while a core stood idle.
// (A front per m was measured no faster: each then reads the block's θ_k on its own.)
class ChannelSums {
 public:
  ChannelSums(const std::vector<std::size_t>& grid, std::size_t rows)
      : grid_(grid), rows_(rows), sum_sq_(grid.size(), 0.0L) {
    std::size_t near = 0;
    while (near < grid.size() && 2 * grid[near] <= kNearSpanRows) ++near;
    if (near > 0) fronts_.push_back({0, near});
    if (near < grid.size()) fronts_.push_back({near, grid.size()});
  }

  bool done() const {
    return std::all_of(fronts_.begin(), fronts_.end(), [&](const Front& f) { return done(f); });
  }
  // The oldest θ index a block still reads (rows_ when every block is done).
  std::size_t oldest() const {
    std::size_t k = rows_;
    for (const Front& f : fronts_)
      if (!done(f)) k = std::min(k, f.k0);
    return k;
  }
  // Sums every block whose θ are among θ_0 … θ_read; false when there was none.
  bool sum_ready(const PhaseRing& ring, std::size_t read) {
    bool any = false;
    for (Front& f : fronts_) any |= sum_front(f, ring, read);
    return any;
  }
  const std::vector<long double>& sums() const { return sum_sq_; }

 private:
  struct Front {
    std::size_t i0, i1;  // grid_[i0 … i1)
    std::size_t k0 = 0;  // the next block
  };
  std::size_t k_end(std::size_t i) const { return rows_ + 1 - 2 * grid_[i]; }  // k = 0 … N − 2m
  bool done(const Front& f) const { return f.k0 >= k_end(f.i0); }
  bool sum_front(Front& f, const PhaseRing& ring, std::size_t read) {
    bool any = false;
    for (; !done(f); f.k0 += kBlock, any = true) {
      const std::size_t k0 = f.k0;
      std::size_t m_top = 0;  // the largest m whose k still reach this block
      for (std::size_t i = f.i0; i < f.i1; ++i)
        if (k0 < k_end(i)) m_top = grid_[i];
      if (std::min(rows_, k0 + kBlock - 1 + 2 * m_top) > read) break;
      for (std::size_t i = f.i0; i < f.i1 && k0 < k_end(i); ++i) {
        const std::size_t m = grid_[i], k1 = std::min(k0 + kBlock, k_end(i));
        sum_sq_[i] += block_sum(ring.from(k0), ring.from(k0 + m), ring.from(k0 + 2 * m), k1 - k0);
      }
    }
    return any;
  }
  const std::vector<std::size_t>& grid_;
  std::size_t rows_;
  std::vector<Front> fronts_;
  std::vector<long double> sum_sq_;
};

// A pass over the table: its columns, each with its ring and sums, shared by the threads
// that run it. The table is read by one thread at a time, in row order, into every ring; a
// channel is summed by one thread at a time, in block order. Any thread does whichever is
// ready, so the reading and the six channels' sums spread over the cores by themselves.
struct Channel {
  Channel(std::size_t column_, std::size_t slots, const std::vector<std::size_t>& grid,
          std::size_t rows)
      : column(column_), ring(slots), sums(grid, rows) {
    ring.put_at(0, 0.0);  // θ_0
  }
  std::size_t column;
  PhaseRing ring;
  ChannelSums sums;
  std::atomic<std::size_t> oldest{0};  // sums.oldest(), for the reader's room check
  std::atomic<bool> finished{false};
  std::atomic_flag busy = ATOMIC_FLAG_INIT;
};

struct Pass {
  Pass(const RowReader& reader_, std::size_t rows_, std::size_t row_stride_,
       const std::vector<std::size_t>& grid_,
       const std::function<void(std::size_t, bool)>& on_rows_done_, bool last_pass_,
       std::vector<std::size_t> columns_)
      : reader(reader_),
        rows(rows_),
        row_stride(row_stride_),
        grid(grid_),
        on_rows_done(on_rows_done_),
        last_pass(last_pass_),
        columns(std::move(columns_)) {}
  const RowReader& reader;
  std::size_t rows, row_stride;
  const std::vector<std::size_t>& grid;
  const std::function<void(std::size_t, bool)>& on_rows_done;
  bool last_pass;
  std::vector<std::size_t> columns;
  std::vector<std::unique_ptr<Channel>> channels;  // empty when the grid is
  std::size_t slots = 1;
  // The reader's state: touched only by the thread that holds `reading`.
  std::atomic_flag reading = ATOMIC_FLAG_INIT;
  std::array<double, kMaxColumnsPerPass> s{}, e{};  // θ = s + e (accumulate)
  std::array<double, kMaxColumnsPerPass> off{};
  std::size_t reported = 0;
  std::atomic<std::size_t> read{0};          // rows read: θ_0 … θ_read are in the rings
  std::atomic<std::size_t> populated{0};     // ring slots [0, populated) handed out to populate
  std::atomic<std::uint64_t> generation{0};  // bumped on every step forward, for waiting
  std::atomic<bool> failed{false};
  std::mutex error_mutex;
  std::exception_ptr error;
};

// The offsets removed before summing: the mean of the first kOffsetRows rows (allan.hpp).
// Read a stretch at a time like the pass, so that a reader's buffer is never larger than a
// stretch: 2^16 rows at once were 3.7 MB of fresh pages, ~12 ms of faults on a VM.
void set_offsets(Pass& p) {
  const std::size_t head = std::min(p.rows, kOffsetRows);
  std::array<long double, kMaxColumnsPerPass> sum{};
  for (std::size_t a = 0; a < head; a += kStretchRows) {
    const std::size_t b = std::min(head, a + kStretchRows);
    const double* rows = p.reader(a, b - a);
    for (std::size_t c = 0; c < p.columns.size(); ++c)
      for (std::size_t i = 0; i < b - a; ++i) sum[c] += rows[i * p.row_stride + p.columns[c]];
  }
  for (std::size_t c = 0; c < p.columns.size(); ++c)
    p.off[c] = head ? static_cast<double>(sum[c] / static_cast<long double>(head)) : 0.0;
}

// The first row of column `column` in [r0, r1) of the chunk that starts at row `base` whose
// sample is not finite, or where the running sum (from s) overflows, thrown.
[[noreturn]] void throw_non_finite(const Pass& p, const double* chunk, std::size_t base,
                                   std::size_t r0, std::size_t r1, std::size_t column, double off,
                                   double s) {
  for (std::size_t i = r0; i < r1; ++i) {
    const double v = chunk[(i - base) * p.row_stride + column];
    if (!std::isfinite(v)) throw NonFiniteSample(i, column);
    s += v - off;
    if (!std::isfinite(s)) throw NonFiniteSample(i, column, "the running sum overflows");
  }
  throw NonFiniteSample(r1 - 1, column, "the running sum overflows");
}

// θ of K columns over rows [r0, r1) of the chunk that starts at row `base`, the first into slot
// `at` of each ring (rings may be empty: nothing stored). Each running sum is a double s with
// the rounding errors of its adds gathered in e (Knuth's TwoSum, exact in binary64 without
// FMA or reassociation), and θ = s + e: the sum to ~2^-106 relative, rounded once — at least
// as accurate as a long double sum, and in SSE registers, so that all six columns go in one
// walk over the rows (six long double sums did not fit the x87 stack). A non-finite sample
// makes s non-finite for good (∞ + x is ∞ or NaN), so one check a stretch finds it.
template <std::size_t K>
void accumulate(const Pass& p, const double* chunk, std::size_t base, std::size_t r0,
                std::size_t r1, std::size_t at, const std::size_t* columns, const double* off,
                double* s_io, double* e_io, double* const* rings) {
  double s[K], e[K];
  for (std::size_t c = 0; c < K; ++c) s[c] = s_io[c], e[c] = e_io[c];
  const std::size_t slots = p.slots;
  for (std::size_t i = r0; i < r1; ++i) {
    const double* row = chunk + (i - base) * p.row_stride;
#pragma GCC unroll 6
    for (std::size_t c = 0; c < K; ++c) {
      const double v = row[columns[c]] - off[c];
      const double t = s[c] + v;
      const double z = t - s[c];
      e[c] += (s[c] - (t - z)) + (v - z);
      s[c] = t;
      if (rings[c] == nullptr) continue;
      const double theta = t + e[c];
      rings[c][at] = theta;
      if (at < kBlock) rings[c][slots + at] = theta;  // the overhang (PhaseRing)
    }
    at = at + 1 == slots ? 0 : at + 1;
  }
  for (std::size_t c = 0; c < K; ++c) {
    if (!std::isfinite(s[c]) || !std::isfinite(e[c]))
      throw_non_finite(p, chunk, base, r0, r1, columns[c], off[c], s_io[c]);
    s_io[c] = s[c], e_io[c] = e[c];
  }
}

// accumulate for a pass of G columns, all of them in one walk over the rows.
using AccumulateFn = void (*)(const Pass&, const double*, std::size_t, std::size_t, std::size_t,
                              std::size_t, const std::size_t*, const double*, double*, double*,
                              double* const*);
constexpr std::array<AccumulateFn, kMaxColumnsPerPass + 1> kAccumulate = {
    nullptr,        &accumulate<1>, &accumulate<2>, &accumulate<3>,
    &accumulate<4>, &accumulate<5>, &accumulate<6>};

// Reads the next rows (at most kReadRows, never past the slot of the oldest θ a block still
// reads): θ_k = Σ_{i<k} (y_i − offset) in sample units (τ0 is applied at the end), summed
// to ~2^-106 and stored as double (accumulate). In stretches of kStretchRows (in L2), all
// columns in one walk. False when there was no room.
bool read_some(Pass& p) {
  const std::size_t read = p.read.load(std::memory_order_relaxed);
  std::size_t room = p.rows;
  for (const auto& c : p.channels)
    room = std::min(room, c->oldest.load(std::memory_order_acquire) + p.slots - 1);
  const std::size_t r1 = std::min({p.rows, read + kReadRows, room});
  if (r1 <= read) return false;
  const std::size_t G = p.columns.size();
  std::array<double*, kMaxColumnsPerPass> rings{};
  for (std::size_t c = 0; c < p.channels.size(); ++c) rings[c] = p.channels[c]->ring.data();
  const std::size_t at0 = p.channels.empty() ? 0 : p.channels.front()->ring.slot(read + 1);
  for (std::size_t a = read; a < r1; a += kStretchRows) {
    const std::size_t b = std::min(r1, a + kStretchRows);
    const std::size_t at = p.channels.empty() ? 0 : (at0 + (a - read)) % p.slots;
    // A stretch at a time from the reader too: what it does with the rows (standcal checks the
    // t column) then brings them into L2 for the walk below, where a whole read's
    // rows (1.8 MB) had left L2 before the first column was taken.
    const double* chunk = p.reader(a, b - a);
    kAccumulate[G](p, chunk, a, a, b, at, p.columns.data(), p.off.data(), p.s.data(), p.e.data(),
                   rings.data());
  }
  p.read.store(r1, std::memory_order_release);
  if (p.on_rows_done && (r1 - p.reported >= kProgressRows || r1 == p.rows))
    p.on_rows_done(p.reported = r1, p.last_pass);
  return true;
}

// The blocks of one channel that the rows read so far allow, if no other thread has it.
bool sum_some(Pass& p, Channel& c) {
  if (c.finished.load(std::memory_order_acquire) || c.busy.test_and_set(std::memory_order_acquire))
    return false;
  const bool any = c.sums.sum_ready(c.ring, p.read.load(std::memory_order_acquire));
  c.oldest.store(c.sums.oldest(), std::memory_order_release);
  if (c.sums.done()) c.finished.store(true, std::memory_order_release);
  c.busy.clear(std::memory_order_release);
  return any;
}

// Faults in the next kPopulateSlots of every ring, ahead of the reader's first lap; false
// when there is nothing left to do.
bool populate_some(Pass& p) {
  if (p.channels.empty() || p.populated.load(std::memory_order_relaxed) >= p.slots) return false;
  const std::size_t from = p.populated.fetch_add(kPopulateSlots, std::memory_order_relaxed);
  if (from >= p.slots || from + kPopulateSlots <= p.read.load(std::memory_order_relaxed))
    return from < p.slots;  // the reader is past it already: nothing to gain
  for (auto& c : p.channels) c->ring.populate(from, from + kPopulateSlots);
  return true;
}

// Rows read beyond what the sums of the slowest channel need next: while this is short of
// kLeadRows, a thread that can read does so before it sums.
std::size_t reader_lead(const Pass& p) {
  std::size_t lead = p.rows;
  const std::size_t read = p.read.load(std::memory_order_acquire);
  for (const auto& c : p.channels) {
    if (c->finished.load(std::memory_order_acquire)) continue;
    const std::size_t wanted = c->oldest.load(std::memory_order_acquire) + 2 * p.grid.back();
    lead = std::min(lead, read > wanted ? read - wanted : 0);
  }
  return lead;
}

// Reads the next rows if no other thread is reading and the pass has not failed; false when
// it did not.
bool try_read(Pass& p) {
  if (p.failed.load(std::memory_order_acquire) ||
      p.read.load(std::memory_order_relaxed) >= p.rows ||
      p.reading.test_and_set(std::memory_order_acquire))
    return false;
  bool progressed = false;
  try {
    progressed = read_some(p);
  } catch (...) {
    const std::lock_guard<std::mutex> lock(p.error_mutex);
    if (!p.error) p.error = std::current_exception();
    p.failed.store(true, std::memory_order_release);
    progressed = true;
  }
  p.reading.clear(std::memory_order_release);
  return progressed;
}

// Wakes the threads waiting for a step forward.
void announce(Pass& p) {
  p.generation.fetch_add(1, std::memory_order_acq_rel);
  p.generation.notify_all();
}

// One thread of a pass: reads while the reader's lead is short, sums whatever channel is
// ready, reads when there is room, until every row is read and every channel summed; waits
// when none of it can go on. (Summing first and reading only when nothing was ready kept the
// sums right behind the reader: each new chunk was summed at once, and the other thread then
// waited for the next read, ~0.09 s of 0.3 s for 10⁷ × 6.)
void run_thread(Pass& p, std::size_t first) {
  const std::size_t n = p.channels.size();
  while (!p.failed.load(std::memory_order_acquire)) {
    const std::uint64_t seen = p.generation.load(std::memory_order_acquire);
    bool progressed = false, finished = p.read.load(std::memory_order_acquire) == p.rows;
    // Each read is announced at once: a near front may be waiting for it (ChannelSums).
    while (!p.channels.empty() && reader_lead(p) < kLeadRows && try_read(p)) announce(p);
    for (std::size_t i = 0; i < n; ++i) {
      Channel& c = *p.channels[(first + i) % n];
      progressed |= sum_some(p, c);
      finished &= c.finished.load(std::memory_order_acquire);
    }
    if (finished) break;  // and wake the others, so that they see it too
    progressed |= try_read(p);
    if (progressed)
      announce(p);
    else if (p.generation.load(std::memory_order_acquire) == seen && !populate_some(p))
      p.generation.wait(seen, std::memory_order_acquire);
  }
  announce(p);
}

void fill_curve(AllanCurve& curve, const std::vector<long double>& sum_sq,
                const std::vector<std::size_t>& grid, double tau0, double confidence) {
  curve.points.reserve(grid.size());
  for (std::size_t i = 0; i < grid.size(); ++i) {
    AllanPoint p;
    p.m = grid[i];
    p.tau_s = static_cast<double>(p.m) * tau0;
    p.terms = curve.samples + 1 - 2 * p.m;
    // σ² = τ0² ΣΔ²S² / (2 m² τ0² terms) = ΣΔ²S² / (2 m² terms): τ0 cancels, units of y².
    const long double md = static_cast<long double>(p.m);
    p.avar = static_cast<double>(sum_sq[i] / (2.0L * md * md * static_cast<long double>(p.terms)));
    p.adev = std::sqrt(p.avar);
    curve.points.push_back(p);
  }
  set_confidence(curve, std::vector<NoiseType>(curve.points.size(), NoiseType::white_fm),
                 confidence);
}

std::size_t thread_count(const AllanOptions& options) {
  if (options.threads != 0) return options.threads;
  return std::max(1u, std::thread::hardware_concurrency());
}

// Columns [g0, g1) in one pass over the table; an exception (a non-finite sample, one from
// on_rows_done) stops every thread and is rethrown here.
void run_pass(Pass& p, std::vector<AllanCurve>& curves, std::size_t g0, double tau0,
              const AllanOptions& options) {
  if (!p.grid.empty()) {
    const std::size_t m_max = p.grid.back();
    p.slots = (2 * m_max + kReadRows + std::min(kRingSlackRows, m_max)) / kBlock * kBlock +
              kRingBlocks * kBlock;
    for (std::size_t c : p.columns)
      p.channels.push_back(std::make_unique<Channel>(c, p.slots, p.grid, p.rows));
  }
  set_offsets(p);
  const std::size_t threads = thread_count(options);
  std::vector<std::thread> pool;
  for (std::size_t t = 1; t < threads; ++t) pool.emplace_back(run_thread, std::ref(p), t);
  run_thread(p, 0);
  for (auto& t : pool) t.join();
  if (p.error) std::rethrow_exception(p.error);
  for (std::size_t c = 0; c < p.channels.size(); ++c)
    fill_curve(curves[g0 + c], p.channels[c]->sums.sums(), p.grid, tau0, options.confidence);
}

}  // namespace

std::vector<AllanCurve> overlapping_adev_columns(
    const double* table, std::size_t rows, std::size_t row_stride,
    const std::vector<std::size_t>& columns, double rate_hz, const AllanOptions& options,
    const std::function<void(std::size_t, bool)>& on_rows_done) {
  const RowReader in_memory = [table, row_stride](std::size_t first, std::size_t) {
    return table + first * row_stride;
  };
  return overlapping_adev_columns(in_memory, rows, row_stride, columns, rate_hz, options,
                                  on_rows_done);
}

std::vector<AllanCurve> overlapping_adev_columns(
    const RowReader& read, std::size_t rows, std::size_t row_stride,
    const std::vector<std::size_t>& columns, double rate_hz, const AllanOptions& options,
    const std::function<void(std::size_t, bool)>& on_rows_done) {
  check_rate(rate_hz);
  const std::size_t C = columns.size();
  std::vector<AllanCurve> curves(C);
  for (AllanCurve& c : curves) {
    c.rate_hz = rate_hz;
    c.samples = rows;
  }
  if (C == 0) return curves;
  const std::vector<std::size_t> grid = allan_m_grid(rows, options);
  const std::size_t G =
      std::min(options.columns_per_pass == 0 ? C : options.columns_per_pass, kMaxColumnsPerPass);
  for (std::size_t g0 = 0; g0 < C; g0 += G) {
    const std::size_t g1 = std::min(C, g0 + G);
    Pass pass(read, rows, row_stride, grid, on_rows_done, g1 == C,
              std::vector<std::size_t>(columns.begin() + g0, columns.begin() + g1));
    run_pass(pass, curves, g0, 1.0 / rate_hz, options);
  }
  return curves;
}

double edf_overlapping(NoiseType noise, std::size_t n_samples, std::size_t m) {
  // NIST SP 1065 Table 5 uses N = number of phase points = rate samples + 1.
  const double N = static_cast<double>(n_samples) + 1.0;
  const double md = static_cast<double>(m);
  double edf = 0.0;
  switch (noise) {
    case NoiseType::white_pm:
      edf = (N + 1.0) * (N - 2.0 * md) / (2.0 * (N - md));
      break;
    case NoiseType::flicker_pm: {
      const double a = std::log((N - 1.0) / (2.0 * md));
      const double b = std::log((2.0 * md + 1.0) * (N - 1.0) / 4.0);
      edf = (a > 0.0 && b > 0.0) ? std::exp(std::sqrt(a * b)) : 1.0;
      break;
    }
    case NoiseType::white_fm:
      edf = (3.0 * (N - 1.0) / (2.0 * md) - 2.0 * (N - 2.0) / N) * (4.0 * md * md) /
            (4.0 * md * md + 5.0);
      break;
    case NoiseType::flicker_fm:
      // m = 1: 2(N−2)²/(2.3N−4.9) — SP 1065's form; some codes drop the square, which would
      // give edf < 1 for any N and is plainly a typo.
      edf = (m == 1) ? 2.0 * (N - 2.0) * (N - 2.0) / (2.3 * N - 4.9)
                     : 5.0 * N * N / (4.0 * md * (N + 3.0 * md));
      break;
    case NoiseType::random_walk_fm:
      edf = (N - 2.0) / md * ((N - 1.0) * (N - 1.0) - 3.0 * md * (N - 1.0) + 4.0 * md * md) /
            ((N - 3.0) * (N - 3.0));
      break;
  }
  if (!std::isfinite(edf) || edf < 1e-3) edf = 1e-3;
  return edf;
}

double chi2_quantile(double p, double nu) {
  if (!(p > 0.0 && p < 1.0) || !(nu > 0.0))
    throw std::invalid_argument("chi2_quantile: need 0 < p < 1 and nu > 0");
  // Boost.Math inverts P(ν/2, x/2) with Temme's uniform asymptotics where ν is large: a few
  // µs a call at ν = 10⁷, where the series of a hand-written incomplete gamma needed ~10⁴
  // terms a call and stopped short of convergence (1.8e-7 relative at ν = 3·10⁷). In double,
  // not promoted to long double: the same to 2e-15 relative, measured, at a fifth of the
  // time. An overflow (p → 1 at a tiny ν) gives +∞, whose bound is 0, instead of throwing.
  using Policy = boost::math::policies::policy<
      boost::math::policies::promote_double<false>,
      boost::math::policies::overflow_error<boost::math::policies::ignore_error>>;
  const double x =
      boost::math::quantile(boost::math::chi_squared_distribution<double, Policy>(nu), p);
  // An underflow (p → 0 at a tiny ν, the quantile below 10⁻³⁰⁸) would make a bound infinite.
  return std::max(x, std::numeric_limits<double>::min());
}

void set_confidence(AllanCurve& curve, const std::vector<NoiseType>& noise, double confidence) {
  const double p_lo = 0.5 * (1.0 - confidence);
  const double p_hi = 1.0 - p_lo;
  for (std::size_t i = 0; i < curve.points.size(); ++i) {
    AllanPoint& p = curve.points[i];
    p.noise = i < noise.size() ? noise[i] : NoiseType::white_fm;
    p.edf = edf_overlapping(p.noise, curve.samples, p.m);
    p.adev_lower = p.adev * std::sqrt(p.edf / chi2_quantile(p_hi, p.edf));
    p.adev_upper = p.adev * std::sqrt(p.edf / chi2_quantile(p_lo, p.edf));
  }
}

StreamingAllan::StreamingAllan(double rate_hz, std::size_t max_m, const AllanOptions& options)
    : rate_hz_(rate_hz), options_(options) {
  check_rate(rate_hz);
  if (max_m == 0) throw std::invalid_argument("StreamingAllan: max_m must be ≥ 1");
  AllanOptions grid_options = options;
  grid_options.max_m = max_m;
  // allan_m_grid caps at N/4; here N is open-ended, so ask for a grid as if N were huge.
  m_ = allan_m_grid(std::numeric_limits<std::size_t>::max() / 8, grid_options);
  sum_sq_.assign(m_.size(), 0.0L);
  std::size_t ring = 1;
  while (ring < 2 * max_m + 1) ring <<= 1;
  ring_.assign(ring, 0.0L);
  mask_ = ring - 1;
  ring_[0] = 0.0L;  // S_0
}

void StreamingAllan::add(const double* y, std::size_t n, std::size_t stride) {
  if (n == 0) return;
  if (!have_offset_) {
    const std::size_t k = std::min<std::size_t>(n, 1u << 16);
    long double acc = 0.0L;
    for (std::size_t i = 0; i < k; ++i) acc += y[i * stride];
    offset_ = static_cast<double>(acc / static_cast<long double>(k));
    have_offset_ = true;
  }
  for (std::size_t i = 0; i < n; ++i) {
    const double v = y[i * stride];
    if (!std::isfinite(v))
      throw std::invalid_argument("Allan variance: sample " + std::to_string(n_ + i) +
                                  " is not finite");
  }
  for (std::size_t i = 0; i < n; ++i) {
    s_ += y[i * stride] - offset_;
    ++n_;
    ring_[n_ & mask_] = s_;  // S_{n_}
    // The newest term of every m with 2m ≤ n_: k = n_ − 2m.
    for (std::size_t j = 0; j < m_.size(); ++j) {
      const std::size_t m = m_[j];
      if (2 * m > n_) break;
      const long double d = s_ - 2.0L * ring_[(n_ - m) & mask_] + ring_[(n_ - 2 * m) & mask_];
      sum_sq_[j] += d * d;
    }
  }
}

AllanCurve StreamingAllan::curve() const {
  AllanCurve curve;
  curve.rate_hz = rate_hz_;
  curve.samples = n_;
  const double tau0 = 1.0 / rate_hz_;
  for (std::size_t j = 0; j < m_.size(); ++j) {
    const std::size_t m = m_[j];
    if (m > n_ / 4) break;
    AllanPoint p;
    p.m = m;
    p.tau_s = static_cast<double>(m) * tau0;
    p.terms = n_ + 1 - 2 * m;
    const long double md = static_cast<long double>(m);
    p.avar = static_cast<double>(sum_sq_[j] / (2.0L * md * md * static_cast<long double>(p.terms)));
    p.adev = std::sqrt(p.avar);
    curve.points.push_back(p);
  }
  set_confidence(curve, std::vector<NoiseType>(curve.points.size(), NoiseType::white_fm),
                 options_.confidence);
  return curve;
}

}  // namespace calstand::noise
