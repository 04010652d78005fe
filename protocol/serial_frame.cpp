#include "protocol/serial_frame.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <stdexcept>
#include <string>

#include "protocol/checksum.hpp"

namespace calstand::protocol {

namespace {

uint64_t load(std::span<const uint8_t> b, size_t at, int n, ByteOrder order) {
  uint64_t v = 0;
  for (int i = 0; i < n; ++i) {
    const size_t k =
        order == ByteOrder::big ? at + static_cast<size_t>(i) : at + static_cast<size_t>(n - 1 - i);
    v = (v << 8) | b[k];
  }
  return v;
}

void store(std::vector<uint8_t>& b, size_t at, int n, ByteOrder order, uint64_t v) {
  for (int i = 0; i < n; ++i) {
    const size_t k =
        order == ByteOrder::big ? at + static_cast<size_t>(n - 1 - i) : at + static_cast<size_t>(i);
    b[k] = static_cast<uint8_t>(v >> (8 * i));
  }
}

double field_raw(std::span<const uint8_t> b, const SerialField& f, ByteOrder order) {
  const auto at = static_cast<size_t>(f.offset);
  const uint64_t u = load(b, at, field_size(f.type), order);
  switch (f.type) {
    case FieldType::int8:
      return static_cast<int8_t>(u);
    case FieldType::uint8:
      return static_cast<double>(u);
    case FieldType::int16:
      return static_cast<int16_t>(u);
    case FieldType::uint16:
      return static_cast<double>(u);
    case FieldType::int32:
      return static_cast<int32_t>(u);
    case FieldType::uint32:
      return static_cast<double>(u);
    case FieldType::float32:
      return std::bit_cast<float>(static_cast<uint32_t>(u));
  }
  return 0.0;
}

uint64_t clamp_int(double x, double lo, double hi) {
  const double r = std::isnan(x) ? 0.0 : std::clamp(std::round(x), lo, hi);
  return static_cast<uint64_t>(static_cast<int64_t>(r));
}

uint64_t field_bits(const SerialField& f, double value) {
  const double x = value / f.scale;
  switch (f.type) {
    case FieldType::int8:
      return clamp_int(x, -128.0, 127.0);
    case FieldType::uint8:
      return clamp_int(x, 0.0, 255.0);
    case FieldType::int16:
      return clamp_int(x, -32768.0, 32767.0);
    case FieldType::uint16:
      return clamp_int(x, 0.0, 65535.0);
    case FieldType::int32:
      return clamp_int(x, -2147483648.0, 2147483647.0);
    case FieldType::uint32:
      return clamp_int(x, 0.0, 4294967295.0);
    case FieldType::float32:
      return std::bit_cast<uint32_t>(static_cast<float>(x));
  }
  return 0;
}

// Checksum over frame[sync .. length − checksum) compared with the trailing bytes.
bool checksum_ok(std::span<const uint8_t> frame, const SerialFrameSpec& spec) {
  const int cs = checksum_size(spec.checksum);
  const auto body =
      frame.subspan(spec.sync.size(), frame.size() - spec.sync.size() - static_cast<size_t>(cs));
  const size_t at = frame.size() - static_cast<size_t>(cs);
  switch (spec.checksum) {
    case Checksum::none:
      return true;
    case Checksum::xor8:
      return checksum_xor8(body) == frame[at];
    case Checksum::sum8:
      return checksum_sum8(body) == frame[at];
    case Checksum::crc16_ccitt_false:
      return crc16_ccitt_false(body) == load(frame, at, 2, spec.byte_order);
  }
  return false;
}

}  // namespace

int checksum_size(Checksum c) {
  switch (c) {
    case Checksum::none:
      return 0;
    case Checksum::xor8:
    case Checksum::sum8:
      return 1;
    case Checksum::crc16_ccitt_false:
      return 2;
  }
  return 0;
}

int field_size(FieldType t) {
  switch (t) {
    case FieldType::int8:
    case FieldType::uint8:
      return 1;
    case FieldType::int16:
    case FieldType::uint16:
      return 2;
    case FieldType::int32:
    case FieldType::uint32:
    case FieldType::float32:
      return 4;
  }
  return 1;
}

Result<void> validate_serial_frame_spec(const SerialFrameSpec& spec) {
  const int sync = static_cast<int>(spec.sync.size());
  const int cs = checksum_size(spec.checksum);
  if (sync < 1 || sync > 8) return Error{"sync must be 1..8 bytes"};
  if (spec.length < sync + cs || spec.length > 4096) {
    return Error{"length " + std::to_string(spec.length) + " must cover the " +
                 std::to_string(sync) + "-byte sync and the " + std::to_string(cs) +
                 "-byte checksum (and be at most 4096)"};
  }
  std::bitset<kQuantityCount> seen;
  for (const SerialField& f : spec.fields) {
    const int q = static_cast<int>(f.quantity);
    const std::string name(to_string(f.quantity));
    if (q < 0 || q >= kQuantityCount) return Error{"field has an unknown quantity"};
    if (seen[static_cast<size_t>(q)]) return Error{"quantity " + name + " appears twice"};
    seen.set(static_cast<size_t>(q));
    if (f.offset < sync || f.offset + field_size(f.type) > spec.length - cs) {
      return Error{"field " + name + " at offset " + std::to_string(f.offset) +
                   " does not lie between the sync word and the checksum (bytes " +
                   std::to_string(sync) + ".." + std::to_string(spec.length - cs - 1) + ")"};
    }
    if (!std::isfinite(f.scale) || f.scale == 0.0) {
      return Error{"field " + name + " has a scale that is not a finite non-zero number"};
    }
  }
  return success();
}

SerialItem decode_serial_fields(std::span<const uint8_t> frame, const SerialFrameSpec& spec) {
  SerialItem item;
  item.kind = SerialKind::frame;
  for (const SerialField& f : spec.fields) {
    const auto q = static_cast<size_t>(f.quantity);
    item.values[q] = field_raw(frame, f, spec.byte_order) * f.scale;
    item.present.set(q);
  }
  return item;
}

SerialFrameParser::SerialFrameParser(SerialFrameSpec spec) : spec_(std::move(spec)) {
  if (auto ok = validate_serial_frame_spec(spec_); !ok) {
    throw std::invalid_argument("serial frame: " + ok.error().message);
  }
}

void SerialFrameParser::feed(std::span<const uint8_t> bytes) {
  if (pos_ > 0 && (pos_ == buf_.size() || pos_ > 4096)) {
    buf_.erase(buf_.begin(), buf_.begin() + static_cast<std::ptrdiff_t>(pos_));
    pos_ = 0;
  }
  buf_.insert(buf_.end(), bytes.begin(), bytes.end());
}

SerialItem SerialFrameParser::next() {
  const size_t sync_n = spec_.sync.size();
  const auto len = static_cast<size_t>(spec_.length);
  while (true) {
    // Find the sync word; a partial match at the buffer's end is kept for the next feed.
    const auto begin = buf_.begin() + static_cast<std::ptrdiff_t>(pos_);
    const auto it = std::search(begin, buf_.end(), spec_.sync.begin(), spec_.sync.end());
    size_t at = static_cast<size_t>(it - buf_.begin());
    if (it == buf_.end()) {
      // Keep the last sync_n − 1 bytes: they may be the start of a sync word.
      const size_t keep = std::min(buf_.size() - pos_, sync_n - 1);
      at = buf_.size() - keep;
    }
    counters_.garbage_bytes += at - pos_;
    pos_ = at;
    if (it == buf_.end() || buf_.size() - pos_ < len) return {};

    const std::span<const uint8_t> frame(buf_.data() + pos_, len);
    if (!checksum_ok(frame, spec_)) {
      ++counters_.checksum_errors;
      ++pos_;  // resync one byte on: the sync word we locked onto may have been payload
      SerialItem bad;
      bad.kind = SerialKind::bad;
      return bad;
    }
    SerialItem item = decode_serial_fields(frame, spec_);
    pos_ += len;
    ++counters_.frames;
    return item;
  }
}

std::vector<uint8_t> encode_serial_frame(const SerialFrameSpec& spec,
                                         const QuantityValues& values) {
  std::vector<uint8_t> out(static_cast<size_t>(std::max(spec.length, 0)), 0);
  if (!validate_serial_frame_spec(spec)) return out;
  std::copy(spec.sync.begin(), spec.sync.end(), out.begin());
  for (const SerialField& f : spec.fields) {
    store(out, static_cast<size_t>(f.offset), field_size(f.type), spec.byte_order,
          field_bits(f, values[static_cast<size_t>(f.quantity)]));
  }
  const int cs = checksum_size(spec.checksum);
  const std::span<const uint8_t> body(out.data() + spec.sync.size(),
                                      out.size() - spec.sync.size() - static_cast<size_t>(cs));
  const size_t at = out.size() - static_cast<size_t>(cs);
  switch (spec.checksum) {
    case Checksum::none:
      break;
    case Checksum::xor8:
      out[at] = checksum_xor8(body);
      break;
    case Checksum::sum8:
      out[at] = checksum_sum8(body);
      break;
    case Checksum::crc16_ccitt_false:
      store(out, at, 2, spec.byte_order, crc16_ccitt_false(body));
      break;
  }
  return out;
}

}  // namespace calstand::protocol
