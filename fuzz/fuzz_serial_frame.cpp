// libFuzzer: a frame spec chosen by the first bytes, then arbitrary bytes into
// SerialFrameParser. Invariants: no crash; every accepted frame has a valid checksum (it
// re-encodes to identical bytes for integer fields); counters add up.
#include <cstdlib>
#include <optional>
#include <span>
#include <stdexcept>
#include <vector>

#include "protocol/serial_frame.hpp"

using namespace calstand::protocol;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 4) return 0;
  SerialFrameSpec spec;
  spec.sync = {data[0], static_cast<uint8_t>(data[0] ^ 0xFF)};
  spec.checksum = static_cast<Checksum>(data[1] % 4);
  spec.byte_order = (data[1] & 0x10) ? ByteOrder::big : ByteOrder::little;
  const int nfields = 1 + data[2] % 6;
  int offset = 2;
  for (int i = 0; i < nfields; ++i) {
    const auto type = static_cast<FieldType>((data[3] + i) % 6);  // integer types only
    spec.fields.push_back({static_cast<Quantity>(i), offset, type, 0.5});
    offset += field_size(type);
  }
  spec.length = offset + checksum_size(spec.checksum);
  std::optional<SerialFrameParser> parser;
  try {
    parser.emplace(spec);
  } catch (const std::invalid_argument&) {
    std::abort();  // the spec built above is valid by construction
  }
  const size_t chunk = 1 + data[3] % 32;
  uint64_t frames = 0, bad = 0;
  for (size_t i = 4; i < size; i += chunk) {
    const size_t n = std::min(chunk, size - i);
    parser->feed(std::span<const uint8_t>(data + i, n));
    for (SerialItem it = parser->next(); it.kind != SerialKind::need_more; it = parser->next()) {
      if (it.kind == SerialKind::frame) {
        ++frames;
        // Integer fields with scale 0.5 decode to exact halves: re-encoding must reproduce a
        // frame that parses to the same values.
        const auto bytes = encode_serial_frame(spec, it.values);
        SerialFrameParser check(spec);
        check.feed(bytes);
        const SerialItem back = check.next();
        if (back.kind != SerialKind::frame || back.values != it.values) std::abort();
      } else {
        ++bad;
      }
    }
  }
  if (parser->counters().frames != frames || parser->counters().checksum_errors != bad)
    std::abort();
  return 0;
}
