#pragma once
// Turns a stream of CAN frames into IMU samples ([imu] sample_frame (docs/configuration.md),
// [[imu.signal]]).
//
// An IMU spreads one sample over several frames (say accelerometers in 0x100, gyroscopes in
// 0x101, a counter in 0x102). Each frame's signals are extracted as it arrives; the frame whose
// id equals sample_frame (standard or extended alike), once its own signals are extracted,
// completes the sample. A sample is emitted only if every configured quantity arrived since
// the previous sample; otherwise it is counted as incomplete and dropped (a lost frame of the
// group). A frame shorter than a signal it carries is counted and its signals ignored.
//
// Loss detection: with a `counter` signal of L bits, consecutive samples should differ by 1
// modulo 2^L; a gap of d adds d − 1 to `lost`, a repeat (d = 0) counts as a duplicate. The
// counter's raw value (before scale/offset) is used.
//
// Pure: no clock; the caller stamps the sample.

#include <bitset>
#include <cstdint>
#include <optional>
#include <vector>

#include "protocol/can_frame.hpp"
#include "protocol/can_signal_spec.hpp"
#include "protocol/counter_tracker.hpp"
#include "protocol/quantity.hpp"
#include "protocol/serial_frame.hpp"

namespace calstand::protocol {

struct AssembledSample {
  QuantityValues values{};  // index = (int)Quantity, physical units of the signal map
  std::bitset<kQuantityCount> present;
  std::optional<uint64_t> counter;  // raw counter value when a counter signal is configured
};

struct AssemblerCounters {
  uint64_t frames_used = 0;     // frames that carried at least one configured signal
  uint64_t frames_ignored = 0;  // frames with no configured signal and not the sample frame
  uint64_t short_frames = 0;    // dlc too small for a configured signal
  uint64_t samples = 0;
  uint64_t incomplete = 0;  // sample frame arrived before every quantity did
  uint64_t lost = 0;        // samples missing by the counter
  uint64_t duplicates = 0;  // counter repeated
};

class SampleAssembler {
 public:
  // Throws std::invalid_argument if a signal fails validate_signal or a quantity appears twice.
  SampleAssembler(const std::vector<CanSignalSpec>& signals, uint32_t sample_frame_id);

  // Returns the completed sample when `frame` is the sample frame and the sample is whole.
  std::optional<AssembledSample> on_frame(const CanFrame& frame);

  const AssemblerCounters& counters() const { return counters_; }
  std::bitset<kQuantityCount> configured() const { return configured_; }

 private:
  struct FrameSignals {
    uint32_t id;
    bool extended;
    std::vector<CanSignalSpec> signals;
    int bytes_needed;
  };
  std::vector<FrameSignals> frames_;
  uint32_t sample_frame_id_;
  std::bitset<kQuantityCount> configured_;
  AssembledSample pending_;
  CounterTracker counter_{64};
  AssemblerCounters counters_;
};

}  // namespace calstand::protocol
