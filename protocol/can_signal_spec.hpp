#pragma once
// One signal inside a CAN frame ([[imu.signal]] (docs/configuration.md)), with the DBC conventions:
// byte_order little = Intel (start_bit is the LSB), big = Motorola (start_bit is the MSB in
// DBC's sawtooth numbering). physical = raw · scale + offset.

#include <cstdint>

#include "protocol/quantity.hpp"

namespace calstand::protocol {

enum class ByteOrder { little, big };

struct CanSignalSpec {
  Quantity quantity = Quantity::acc_x;
  uint32_t frame_id = 0;
  bool extended = false;
  int start_bit = 0;
  int length = 16;
  ByteOrder byte_order = ByteOrder::little;
  bool is_signed = true;
  double scale = 1.0;
  double offset = 0.0;
};

}  // namespace calstand::protocol
