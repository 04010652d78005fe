#pragma once
// One classic CAN 2.0 frame as every CAN transport here hands it over (SLCAN text, SocketCAN
// struct can_frame, the simulator's emitter). id is 11 bits when !extended, 29 bits when
// extended; dlc is 0..8; data bytes past dlc are zero by convention so that a signal reading
// past the payload reads zeros (decoders check the dlc separately, see can_signal.hpp).

#include <array>
#include <cstdint>

namespace calstand::protocol {

inline constexpr uint32_t kCanStandardIdMax = 0x7FF;
inline constexpr uint32_t kCanExtendedIdMax = 0x1FFFFFFF;

struct CanFrame {
  uint32_t id = 0;
  bool extended = false;
  bool rtr = false;  // remote request: no data, dlc is the requested length
  uint8_t dlc = 0;
  std::array<uint8_t, 8> data{};

  friend bool operator==(const CanFrame&, const CanFrame&) = default;
};

}  // namespace calstand::protocol
