#include "protocol/can_signal.hpp"

#include <cmath>
#include <limits>

namespace calstand::protocol {

namespace {

uint64_t load_le(const CanFrame& f) {
  uint64_t v = 0;
  for (int i = 7; i >= 0; --i) v = (v << 8) | f.data[static_cast<size_t>(i)];
  return v;
}

uint64_t load_be(const CanFrame& f) {
  uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v = (v << 8) | f.data[static_cast<size_t>(i)];
  return v;
}

void store_le(CanFrame& f, uint64_t v) {
  for (size_t i = 0; i < 8; ++i) f.data[i] = static_cast<uint8_t>(v >> (8 * i));
}

void store_be(CanFrame& f, uint64_t v) {
  for (size_t i = 0; i < 8; ++i) f.data[i] = static_cast<uint8_t>(v >> (8 * (7 - i)));
}

uint64_t mask_of(int length) { return length >= 64 ? ~uint64_t{0} : ((uint64_t{1} << length) - 1); }

// Position of the signal's LSB in the 64-bit word the bytes are loaded into: the
// little-endian word for Intel, the big-endian word (byte 0 most significant) for Motorola.
// May be negative for an invalid Motorola spec; validate_signal rejects that.
int lsb_position(const CanSignalSpec& s) {
  if (s.byte_order == ByteOrder::little) return s.start_bit;
  const int byte = s.start_bit / 8;
  const int bit = s.start_bit % 8;
  const int msb = (7 - byte) * 8 + bit;
  return msb - (s.length - 1);
}

}  // namespace

Result<void> validate_signal(const CanSignalSpec& s) {
  if (s.length < 1 || s.length > 64) {
    return Error{"signal length " + std::to_string(s.length) + " is not within 1..64 bits"};
  }
  if (s.start_bit < 0 || s.start_bit > 63) {
    return Error{"start_bit " + std::to_string(s.start_bit) + " is not within 0..63"};
  }
  if (s.byte_order == ByteOrder::little) {
    if (s.start_bit + s.length > 64) {
      return Error{"little-endian signal at start_bit " + std::to_string(s.start_bit) +
                   " with length " + std::to_string(s.length) + " runs past the 8th byte"};
    }
  } else if (lsb_position(s) < 0) {
    return Error{"big-endian signal with MSB at start_bit " + std::to_string(s.start_bit) +
                 " and length " + std::to_string(s.length) + " runs past the 8th byte"};
  }
  if (!std::isfinite(s.scale) || s.scale == 0.0) return Error{"scale must be finite and non-zero"};
  if (!std::isfinite(s.offset)) return Error{"offset must be finite"};
  return success();
}

int signal_bytes_needed(const CanSignalSpec& s) {
  if (s.byte_order == ByteOrder::little) return (s.start_bit + s.length - 1) / 8 + 1;
  // Motorola: the LSB lies in the last byte the signal touches.
  const int lsb = lsb_position(s);
  return 8 - (lsb < 0 ? 0 : lsb) / 8;
}

uint64_t extract_raw(const CanFrame& f, const CanSignalSpec& s) {
  const int lsb = lsb_position(s);
  const uint64_t word = s.byte_order == ByteOrder::little ? load_le(f) : load_be(f);
  // lsb is clamped so that an unvalidated spec still cannot shift out of range.
  const int shift = lsb < 0 ? 0 : (lsb > 63 ? 63 : lsb);
  return (word >> shift) & mask_of(s.length);
}

double extract_signal(const CanFrame& f, const CanSignalSpec& s) {
  const uint64_t raw = extract_raw(f, s);
  double value;
  if (s.is_signed && s.length < 64 && (raw >> (s.length - 1)) & 1u) {
    value = static_cast<double>(static_cast<int64_t>(raw | ~mask_of(s.length)));
  } else if (s.is_signed) {
    value = static_cast<double>(static_cast<int64_t>(raw));
  } else {
    value = static_cast<double>(raw);
  }
  return value * s.scale + s.offset;
}

void insert_signal(CanFrame& f, const CanSignalSpec& s, double physical) {
  const int lsb = lsb_position(s);
  if (lsb < 0 || lsb > 63 || s.length < 1 || s.length > 64) return;  // invalid spec: no-op
  const double x = std::round((physical - s.offset) / s.scale);
  uint64_t raw = 0;
  if (s.is_signed) {
    const double hi = std::ldexp(1.0, s.length - 1) - 1.0;
    const double lo = -std::ldexp(1.0, s.length - 1);
    int64_t r = 0;
    if (std::isnan(x))
      r = 0;
    else if (x >= hi)
      r = s.length == 64 ? std::numeric_limits<int64_t>::max() : static_cast<int64_t>(hi);
    else if (x <= lo)
      r = s.length == 64 ? std::numeric_limits<int64_t>::min() : static_cast<int64_t>(lo);
    else
      r = static_cast<int64_t>(x);
    raw = static_cast<uint64_t>(r) & mask_of(s.length);
  } else {
    const double hi = std::ldexp(1.0, s.length) - 1.0;
    if (std::isnan(x) || x <= 0.0)
      raw = 0;
    else if (x >= hi)
      raw = mask_of(s.length);
    else
      raw = static_cast<uint64_t>(x);
  }
  const uint64_t field = mask_of(s.length) << lsb;
  if (s.byte_order == ByteOrder::little) {
    store_le(f, (load_le(f) & ~field) | (raw << lsb));
  } else {
    store_be(f, (load_be(f) & ~field) | (raw << lsb));
  }
  const int need = signal_bytes_needed(s);
  if (f.dlc < need) f.dlc = static_cast<uint8_t>(need);
}

}  // namespace calstand::protocol
