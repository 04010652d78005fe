#pragma once
// Pieces every ImuSource shares: the decoded quantities → ImuSample conversion and the
// samples-per-second meter behind ImuStats::rate_hz.

#include <bitset>
#include <cstdint>
#include <vector>

#include "drivers/imu_source.hpp"
#include "protocol/can_signal_spec.hpp"
#include "protocol/serial_frame.hpp"

namespace calstand::drivers {

// values indexed by (int)protocol::Quantity; temperature/counter set where present.
ImuSample make_imu_sample(const protocol::QuantityValues& values,
                          std::bitset<protocol::kQuantityCount> present, int64_t t_ns);

// Samples per second over windows of about one second (the last full window; before one
// has completed, the rate since the first sample).
class RateMeter {
 public:
  void on_sample(int64_t t_ns);
  double rate_hz() const { return rate_hz_; }

 private:
  int64_t window_start_ns_ = 0;
  uint64_t in_window_ = 0;
  bool started_ = false;
  double rate_hz_ = 0.0;
};

// The six inertial quantities an IMU must provide; an error naming the missing ones.
Result<void> check_inertial_quantities(std::bitset<protocol::kQuantityCount> configured);

}  // namespace calstand::drivers
