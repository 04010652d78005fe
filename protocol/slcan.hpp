#pragma once
// SLCAN (Lawicel CANUSB ASCII protocol): the text a serial CAN adapter speaks, parsed
// incrementally from bytes, and the host-side encoders.
//
// Adapter → host lines, each ended by '\r' (a '\n' is accepted as a terminator too and an
// empty '\n' line is ignored, for adapters that send "\r\n"):
//   tIIILDD…[TTTT]      standard frame: 3 hex id (≤ 0x7FF), dlc '0'..'8', 2·dlc hex data
//   TIIIIIIIILDD…[TTTT] extended frame: 8 hex id (≤ 0x1FFFFFFF)
//   rIIIL[TTTT], RIIIIIIIIL[TTTT]  remote frames (no data)
//   TTTT                optional timestamp, 4 hex digits, milliseconds 0..59999, wraps at 60000
//   Fxx                 status flags reply to the host's 'F' command
//   "" (a bare '\r'), 'z', 'Z'  positive reply to a command; '\a' (BEL, no '\r') the error reply
// Anything else — garbage, an unknown command letter, a truncated or over-long line, bad hex,
// an id out of range — is one "bad" item, counted, and the parser carries on at the next
// terminator. Nothing is fatal and no input can make the parser hold more than kMaxLine bytes
// of an unterminated line.
//
// Pure: no I/O, no clock. The caller feeds bytes as they arrive and drains next() until it
// returns need_more.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "common/result.hpp"
#include "protocol/can_frame.hpp"

namespace calstand::protocol {

inline constexpr uint16_t kSlcanTimestampWrapMs = 60000;

enum class SlcanKind {
  need_more,  // no complete line buffered
  frame,      // .frame (and .timestamp_ms if the adapter sends timestamps)
  status,     // .status_flags from an 'Fxx' line
  ack,        // '\r', 'z\r' or 'Z\r'
  nack,       // '\a'
  bad,        // a malformed or unknown line, skipped
};

struct SlcanItem {
  SlcanKind kind = SlcanKind::need_more;
  CanFrame frame;
  std::optional<uint16_t> timestamp_ms;
  uint8_t status_flags = 0;
};

struct SlcanCounters {
  uint64_t frames = 0;
  uint64_t bad_lines = 0;  // malformed lines, unknown lines, over-long lines
  uint64_t status_replies = 0;
  uint64_t acks = 0;
  uint64_t nacks = 0;
};

// Decodes one line without its terminator. Returns kind frame/status/ack/bad.
SlcanItem decode_slcan_line(std::string_view line);

class SlcanParser {
 public:
  // Longest valid line: 'T' + 8 id + 1 dlc + 16 data + 4 timestamp = 30 characters.
  static constexpr size_t kMaxLine = 32;

  void feed(std::string_view bytes);
  void feed(const uint8_t* bytes, size_t n) {
    feed(std::string_view(reinterpret_cast<const char*>(bytes), n));
  }
  // The next complete item, or need_more once the buffer holds no complete line.
  SlcanItem next();

  const SlcanCounters& counters() const { return counters_; }
  size_t buffered() const { return buf_.size() - pos_; }

 private:
  std::string buf_;
  size_t pos_ = 0;
  bool discarding_ = false;  // inside an over-long line: drop bytes until its terminator
  SlcanCounters counters_;
};

// Unwraps the 16-bit SLCAN millisecond timestamps (0..59999) into a monotonic count of
// milliseconds since the first one, assuming consecutive timestamps are < 60 s apart.
class SlcanTimestampUnwrapper {
 public:
  int64_t unwrap_ms(uint16_t timestamp_ms);

 private:
  std::optional<uint16_t> last_;
  int64_t base_ms_ = 0;
};

// Host → adapter. encode_slcan gives "tIIILDD…[TTTT]\r" ('T', 'r', 'R' as the frame asks);
// a timestamp is only sent by adapters, the argument exists for simulators and tests.
// Precondition: id within its range, dlc ≤ 8, timestamp < 60000 (values are masked otherwise).
std::string encode_slcan(const CanFrame& frame, std::optional<uint16_t> timestamp_ms = {});

std::string slcan_open_command();   // "O\r"
std::string slcan_close_command();  // "C\r"
// "S0\r" … "S8\r" for 10k, 20k, 50k, 100k, 125k, 250k, 500k, 800k, 1M bit/s; an error for any
// other bitrate.
Result<std::string> slcan_bitrate_command(int bitrate_bps);
// The inverse, for simulators that receive the command: 'S' digit → bit/s.
std::optional<int> slcan_bitrate_from_code(char code);

}  // namespace calstand::protocol
