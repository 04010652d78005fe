#pragma once
// The binary serial IMU protocol of [imu.serial_frame] (docs/configuration.md): fixed-length frames
// that start with a sync word and end with a checksum over the bytes between the two.
//
// Layout: bytes 0 … sync.size()−1 the sync word; fields at byte offsets from the frame start;
// the last checksum_size bytes the checksum (none 0, xor8/sum8 1, crc16-ccitt-false 2 bytes,
// the CRC stored in the frame's byte_order). Field values: physical = raw · scale, multi-byte
// fields in the frame's byte_order, float32 IEEE 754.
//
// The parser is incremental and resynchronises: bytes before a sync word are garbage
// (counted); a frame whose checksum fails is dropped and the search for the next sync word
// starts one byte after the failed one's start, so a sync pattern inside a payload cannot
// lock the parser onto a wrong phase for more than one frame. Pure: no I/O, no clock.

#include <array>
#include <bitset>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "common/result.hpp"
#include "protocol/quantity.hpp"
#include "protocol/serial_frame_spec.hpp"

namespace calstand::protocol {

int checksum_size(Checksum c);
int field_size(FieldType t);

// length covers sync + checksum, fields lie between sync and checksum, scales finite ≠ 0,
// no quantity twice.
Result<void> validate_serial_frame_spec(const SerialFrameSpec& spec);

using QuantityValues = std::array<double, kQuantityCount>;  // index = (int)Quantity

enum class SerialKind { need_more, frame, bad };

struct SerialItem {
  SerialKind kind = SerialKind::need_more;
  QuantityValues values{};
  std::bitset<kQuantityCount> present;  // which quantities the frame carries
};

struct SerialCounters {
  uint64_t frames = 0;
  uint64_t checksum_errors = 0;
  uint64_t garbage_bytes = 0;  // bytes skipped while looking for a sync word
};

// Decodes the fields of one whole frame (no sync or checksum check).
SerialItem decode_serial_fields(std::span<const uint8_t> frame, const SerialFrameSpec& spec);

class SerialFrameParser {
 public:
  // Throws std::invalid_argument when validate_serial_frame_spec fails (a startup error).
  explicit SerialFrameParser(SerialFrameSpec spec);

  void feed(std::span<const uint8_t> bytes);
  // frame, bad (one checksum failure), or need_more; garbage before a sync word is skipped
  // silently and counted.
  SerialItem next();

  const SerialCounters& counters() const { return counters_; }

 private:
  SerialFrameSpec spec_;
  std::vector<uint8_t> buf_;
  size_t pos_ = 0;
  SerialCounters counters_;
};

// One frame with the given values (those of quantities not among the fields are ignored).
// Integer raws are round(value / scale) clamped to the field type's range; NaN encodes 0.
std::vector<uint8_t> encode_serial_frame(const SerialFrameSpec& spec, const QuantityValues& values);

}  // namespace calstand::protocol
