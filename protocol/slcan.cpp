#include "protocol/slcan.hpp"

#include <array>

namespace calstand::protocol {

namespace {

// -1 for a character that is not a hex digit (upper or lower case are both accepted). int16_t,
// not int8_t: the -1 is read as a number, not as a character.
constexpr std::array<int16_t, 256> make_hex_table() {
  std::array<int16_t, 256> t{};
  for (auto& v : t) v = -1;
  for (int c = '0'; c <= '9'; ++c) t[static_cast<size_t>(c)] = static_cast<int16_t>(c - '0');
  for (int c = 'A'; c <= 'F'; ++c) t[static_cast<size_t>(c)] = static_cast<int16_t>(c - 'A' + 10);
  for (int c = 'a'; c <= 'f'; ++c) t[static_cast<size_t>(c)] = static_cast<int16_t>(c - 'a' + 10);
  return t;
}
constexpr auto kHex = make_hex_table();

// Parses n hex digits at p; false if any is not hex.
inline bool parse_hex(const char* p, size_t n, uint32_t& out) {
  uint32_t v = 0;
  for (size_t i = 0; i < n; ++i) {
    const int d = kHex[static_cast<uint8_t>(p[i])];
    if (d < 0) return false;
    v = (v << 4) | static_cast<uint32_t>(d);
  }
  out = v;
  return true;
}

constexpr char kDigits[] = "0123456789ABCDEF";

void append_hex(std::string& s, uint32_t v, int digits) {
  for (int i = digits - 1; i >= 0; --i) s.push_back(kDigits[(v >> (4 * i)) & 0xF]);
}

constexpr std::array<int, 9> kBitrates = {10000,  20000,  50000,  100000, 125000,
                                          250000, 500000, 800000, 1000000};

SlcanItem bad() { return SlcanItem{SlcanKind::bad, {}, {}, 0}; }

}  // namespace

SlcanItem decode_slcan_line(std::string_view line) {
  SlcanItem item;
  if (line.empty()) {
    item.kind = SlcanKind::ack;
    return item;
  }
  const char c = line[0];
  if ((c == 'z' || c == 'Z') && line.size() == 1) {
    item.kind = SlcanKind::ack;
    return item;
  }
  if (c == 'F') {
    uint32_t flags = 0;
    if (line.size() != 3 || !parse_hex(line.data() + 1, 2, flags)) return bad();
    item.kind = SlcanKind::status;
    item.status_flags = static_cast<uint8_t>(flags);
    return item;
  }
  const bool extended = (c == 'T' || c == 'R');
  const bool rtr = (c == 'r' || c == 'R');
  if (!(c == 't' || c == 'T' || rtr)) return bad();

  const size_t id_digits = extended ? 8 : 3;
  if (line.size() < 1 + id_digits + 1) return bad();
  uint32_t id = 0;
  if (!parse_hex(line.data() + 1, id_digits, id)) return bad();
  if (id > (extended ? kCanExtendedIdMax : kCanStandardIdMax)) return bad();
  const char dlc_char = line[1 + id_digits];
  if (dlc_char < '0' || dlc_char > '8') return bad();
  const auto dlc = static_cast<uint8_t>(dlc_char - '0');

  size_t pos = 2 + id_digits;
  CanFrame& f = item.frame;
  f.id = id;
  f.extended = extended;
  f.rtr = rtr;
  f.dlc = dlc;
  if (!rtr) {
    if (line.size() < pos + 2u * dlc) return bad();
    for (size_t i = 0; i < dlc; ++i) {
      const int hi = kHex[static_cast<uint8_t>(line[pos])];
      const int lo = kHex[static_cast<uint8_t>(line[pos + 1])];
      if ((hi | lo) < 0) return bad();
      f.data[i] = static_cast<uint8_t>((hi << 4) | lo);
      pos += 2;
    }
  }
  const size_t rest = line.size() - pos;
  if (rest == 4) {
    uint32_t ts = 0;
    if (!parse_hex(line.data() + pos, 4, ts) || ts >= kSlcanTimestampWrapMs) return bad();
    item.timestamp_ms = static_cast<uint16_t>(ts);
  } else if (rest != 0) {
    return bad();
  }
  item.kind = SlcanKind::frame;
  return item;
}

void SlcanParser::feed(std::string_view bytes) {
  // Compact before growing so that the buffer stays at about one read's worth of bytes.
  if (pos_ > 0 && (pos_ == buf_.size() || pos_ > 4096)) {
    buf_.erase(0, pos_);
    pos_ = 0;
  }
  buf_.append(bytes);
}

SlcanItem SlcanParser::next() {
  while (pos_ < buf_.size()) {
    const char* begin = buf_.data() + pos_;
    const size_t avail = buf_.size() - pos_;
    // Find the terminator: '\r', '\n' or BEL, whichever comes first.
    size_t n = 0;
    while (n < avail && begin[n] != '\r' && begin[n] != '\n' && begin[n] != '\a') ++n;

    if (discarding_) {
      if (n == avail) {  // still inside the over-long line
        pos_ = buf_.size();
        return {};
      }
      discarding_ = false;
      pos_ += n + (begin[n] == '\a' ? 0 : 1);  // a BEL after garbage is still a reply
      continue;
    }
    if (n == avail) {
      if (avail > kMaxLine) {  // no terminator in sight: garbage, drop it and resync
        discarding_ = true;
        pos_ = buf_.size();
        ++counters_.bad_lines;
        return bad();
      }
      return {};  // need more
    }
    const char term = begin[n];
    if (term == '\a') {
      // BEL is a reply on its own; text before it without a terminator is garbage:
      // report the garbage now and the BEL on the next call.
      if (n > 0) {
        pos_ += n;
        ++counters_.bad_lines;
        return bad();
      }
      pos_ += 1;
      ++counters_.nacks;
      return SlcanItem{SlcanKind::nack, {}, {}, 0};
    }
    pos_ += n + 1;
    if (n == 0 && term == '\n') continue;  // the '\n' of a "\r\n" pair
    if (n > kMaxLine) {
      ++counters_.bad_lines;
      return bad();
    }
    SlcanItem item = decode_slcan_line(std::string_view(begin, n));
    switch (item.kind) {
      case SlcanKind::frame:
        ++counters_.frames;
        break;
      case SlcanKind::status:
        ++counters_.status_replies;
        break;
      case SlcanKind::ack:
        ++counters_.acks;
        break;
      case SlcanKind::nack:
        ++counters_.nacks;
        break;
      case SlcanKind::bad:
        ++counters_.bad_lines;
        break;
      case SlcanKind::need_more:
        break;
    }
    return item;
  }
  return {};
}

int64_t SlcanTimestampUnwrapper::unwrap_ms(uint16_t timestamp_ms) {
  const uint16_t ts = timestamp_ms % kSlcanTimestampWrapMs;
  if (last_ && ts < *last_) base_ms_ += kSlcanTimestampWrapMs;
  last_ = ts;
  return base_ms_ + ts;
}

std::string encode_slcan(const CanFrame& frame, std::optional<uint16_t> timestamp_ms) {
  std::string s;
  s.reserve(32);
  const uint8_t dlc = frame.dlc > 8 ? 8 : frame.dlc;
  if (frame.extended) {
    s.push_back(frame.rtr ? 'R' : 'T');
    append_hex(s, frame.id & kCanExtendedIdMax, 8);
  } else {
    s.push_back(frame.rtr ? 'r' : 't');
    append_hex(s, frame.id & kCanStandardIdMax, 3);
  }
  s.push_back(static_cast<char>('0' + dlc));
  if (!frame.rtr) {
    for (size_t i = 0; i < dlc; ++i) append_hex(s, frame.data[i], 2);
  }
  if (timestamp_ms) append_hex(s, *timestamp_ms % kSlcanTimestampWrapMs, 4);
  s.push_back('\r');
  return s;
}

std::string slcan_open_command() { return "O\r"; }
std::string slcan_close_command() { return "C\r"; }

Result<std::string> slcan_bitrate_command(int bitrate_bps) {
  for (size_t i = 0; i < kBitrates.size(); ++i) {
    if (kBitrates[i] == bitrate_bps) {
      return std::string{'S', static_cast<char>('0' + i), '\r'};
    }
  }
  return Error{"SLCAN has no code for a CAN bitrate of " + std::to_string(bitrate_bps) +
               " bit/s (10000, 20000, 50000, 100000, 125000, 250000, 500000, 800000, 1000000)"};
}

std::optional<int> slcan_bitrate_from_code(char code) {
  if (code < '0' || code > '8') return std::nullopt;
  return kBitrates[static_cast<size_t>(code - '0')];
}

}  // namespace calstand::protocol
