#pragma once
// Pieces every ImuSource shares: the decoded quantities → ImuSample conversion and the
// samples-per-second meter behind ImuStats::rate_hz.

#include <bitset>
#include <cstdint>
#include <deque>
#include <string>
#include <vector>

#include "drivers/imu_source.hpp"
#include "protocol/can_signal_spec.hpp"
#include "protocol/serial_frame.hpp"

namespace calstand::drivers {

// values indexed by (int)protocol::Quantity; temperature/counter set where present.
ImuSample make_imu_sample(const protocol::QuantityValues& values,
                          std::bitset<protocol::kQuantityCount> present, int64_t t_ns);

// Samples per second from steady-state arrivals. Old bytes that waited in an adapter's
// buffer arrive in a burst after the line is opened, and a window that holds the burst counts
// them as if they had come at the stream's rate (a 500 Hz IMU read 1,377 Hz). So: the reads
// of the last kWindow_s are split at kSegments anchor reads spaced evenly in time; each
// segment's rate is the samples the reads after its first anchor brought divided by the time
// between its anchors (exact between two reads, whatever the read interval); the rate is the
// median of the segment rates, which a burst shorter than half the window cannot move. Before
// the window holds kMinSpan_s of reads, the plain mean rate since the first read. No sample
// for kSilence_s: 0. Samples are reported with the time of the read that completed them.
class RateMeter {
 public:
  static constexpr double kWindow_s = 2.0;
  static constexpr int kSegments = 8;
  static constexpr double kMinSpan_s = 0.5;
  static constexpr double kSilence_s = 1.0;

  void on_sample(int64_t t_ns);
  // The rate as of now_ns (recomputed at most every 50 ms of now_ns).
  double rate_hz(int64_t now_ns) const;
  // The rate as of the last sample's read.
  double rate_hz() const { return rate_hz(last_t_ns_); }

 private:
  struct Read {
    int64_t t_ns;
    uint64_t samples;
  };
  double compute(int64_t now_ns) const;
  std::deque<Read> reads_;  // oldest first; the first one is an anchor older than the window
  int64_t last_t_ns_ = 0;
  mutable int64_t cached_at_ns_ = -1;
  mutable double cached_hz_ = 0.0;
};

// The serial line of an IMU (a plain serial IMU or an SLCAN adapter): resolves `device` (a path
// or usb:VID:PID[:SERIAL]) into device_path and opens it raw at `baud`. Errors begin "IMU: ".
Result<int> open_imu_line(const std::string& device, int baud, std::string& device_path);

// The six inertial quantities an IMU must provide; an error naming the missing ones.
Result<void> check_inertial_quantities(std::bitset<protocol::kQuantityCount> configured);

}  // namespace calstand::drivers
