#pragma once
// The kernel side of SocketCAN, without a kernel: struct can_frame ↔ protocol::CanFrame, error
// frames → a readable bus condition, and SO_TIMESTAMP (CLOCK_REALTIME) → CLOCK_MONOTONIC.
// Pure functions over the linux/can.h structs, unit-tested on hosts without AF_CAN.

#include <linux/can.h>

#include <cstdint>
#include <optional>
#include <string>

#include "protocol/can_frame.hpp"

namespace calstand::drivers {

// A data or remote frame; nullopt for an error frame (CAN_ERR_FLAG) or a dlc above 8.
std::optional<protocol::CanFrame> from_linux_frame(const can_frame& f);
can_frame to_linux_frame(const protocol::CanFrame& f);

struct CanBusCondition {
  bool bus_off = false;
  bool error_passive = false;  // RX or TX error passive
  bool error_warning = false;  // RX or TX warning level
  bool rx_overflow = false;
  bool restarted = false;
  bool other = false;            // protocol violation, missing ACK, lost arbitration, …
  std::string describe() const;  // "bus-off", "error-passive, rx-overflow", …
};

// Decodes an error frame (CAN_ERR_FLAG set); nullopt for any other frame.
std::optional<CanBusCondition> decode_error_frame(const can_frame& f);

// SO_TIMESTAMP stamps with CLOCK_REALTIME; we move it onto CLOCK_MONOTONIC by the offset
// between the two clocks read together at receive time (both now_*), which keeps the kernel's
// arrival time but shares the daemon's one monotonic clock.
inline int64_t realtime_to_monotonic_ns(int64_t stamp_real_ns, int64_t now_real_ns,
                                        int64_t now_mono_ns) {
  return now_mono_ns - (now_real_ns - stamp_real_ns);
}

}  // namespace calstand::drivers
