#pragma once
// ChunkStamper: timestamps for the samples that one read of a serial line completes.
//
// The bytes of several samples wait in the kernel's buffer between two reads (the line is
// read at most every `imu.read_interval_ms`, and a USB adapter delivers in bursts anyway), so
// they all arrive at the read's CLOCK_MONOTONIC time. Stamping each with that time would
// repeat timestamps, and downstream t must increase (NPY samples, Allan, settle windows).
// The samples are therefore spread back from the read's time at the measured sample period:
// the last one gets the read's time, the one before it one period earlier, and so on, never
// reaching back to the previous read's last sample (if the period does not fit, the spacing
// shrinks to fit). The error this leaves is the arrival jitter of the read itself.

#include <cstdint>
#include <vector>

#include "drivers/imu_source.hpp"

namespace calstand::drivers {

class ChunkStamper {
 public:
  void add(const ImuSample& s) { pending_.push_back(s); }

  // Stamps the pending samples and hands them to emit(const ImuSample&) in order; stops (and
  // drops the rest) when emit returns false. rate_hz ≤ 0 means not yet measured.
  template <typename F>
  void flush(int64_t read_t_ns, double rate_hz, F&& emit) {
    stamp(read_t_ns, rate_hz);
    for (const ImuSample& s : pending_) {
      if (!emit(s)) break;
    }
    pending_.clear();
  }

 private:
  void stamp(int64_t read_t_ns, double rate_hz);

  std::vector<ImuSample> pending_;
  int64_t last_t_ns_ = 0;  // the last stamped sample, 0 before the first
};

}  // namespace calstand::drivers
