#pragma once
// The binary serial IMU frame ([imu.serial_frame] (docs/configuration.md)): a sync word, fixed
// length (sync and checksum included), fields at byte offsets, and a trailing checksum over the
// bytes after the sync word and before the checksum.

#include <cstdint>
#include <vector>

#include "protocol/can_signal_spec.hpp"
#include "protocol/quantity.hpp"

namespace calstand::protocol {

enum class Checksum { none, xor8, sum8, crc16_ccitt_false };
enum class FieldType { int8, uint8, int16, uint16, int32, uint32, float32 };

struct SerialField {
  Quantity quantity = Quantity::acc_x;
  int offset = 0;  // bytes from the start of the frame (the sync word's first byte)
  FieldType type = FieldType::int16;
  double scale = 1.0;
};

struct SerialFrameSpec {
  std::vector<uint8_t> sync = {0xAA, 0x55};
  int length = 0;  // whole frame in bytes
  Checksum checksum = Checksum::none;
  ByteOrder byte_order = ByteOrder::little;
  std::vector<SerialField> fields;
};

}  // namespace calstand::protocol
