#pragma once
// SampleBuffer: hands IMU samples from the io_context thread (where the ImuSource delivers
// them) to the table thread (where the session runs), the only state those two threads share
// besides posted messages. One mutex, held for a push or a copy, never across I/O.
//
// The session asks for two things: a recent window (to judge whether the IMU has settled) and
// every sample between begin_recording() and take_recording() (the dwell). The buffer also
// remembers when the last sample came and whether the source reported an error, so the table
// thread can stop the table on an IMU stall. The error is cleared by the next sample: it
// describes a stream that stopped, and a sample means it flows again.

#include <cstdint>
#include <deque>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "drivers/imu_source.hpp"

namespace calstand::daemon {

class SampleBuffer {
 public:
  explicit SampleBuffer(size_t window_capacity = 4096) : capacity_(window_capacity) {}

  // io_context thread.
  void push(const drivers::ImuSample& s);
  void report_error(const std::string& message);

  // Table thread.
  std::vector<drivers::ImuSample> window_since(int64_t t_ns) const;
  void begin_recording();
  std::vector<drivers::ImuSample> take_recording();       // stops recording
  int64_t last_sample_t_ns() const;                       // 0 before the first sample
  std::optional<drivers::ImuSample> last_sample() const;  // nullopt before the first sample
  uint64_t total_samples() const;
  std::optional<std::string> last_error() const;
  void clear_error();

 private:
  mutable std::mutex mutex_;
  size_t capacity_;
  std::deque<drivers::ImuSample> window_;
  std::vector<drivers::ImuSample> recording_;
  bool recording_on_ = false;
  int64_t last_t_ns_ = 0;
  uint64_t total_ = 0;
  std::optional<std::string> error_;
};

}  // namespace calstand::daemon
