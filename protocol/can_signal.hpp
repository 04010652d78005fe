#pragma once
// Extracting and inserting one signal of a CAN frame ([[imu.signal]] (docs/configuration.md)) with
// DBC's conventions.
//
// Bits are numbered as DBC numbers them: bit k is bit (k mod 8) of data byte k / 8, bit 0 the
// least significant.
//   little (Intel, DBC "@1"): start_bit is the signal's least significant bit; the signal
//     occupies bits start_bit … start_bit + length − 1 counting upward through the bytes.
//   big (Motorola, DBC "@0"): start_bit is the signal's most significant bit; going toward the
//     LSB the bit number decreases within a byte and continues at bit 7 of the next byte
//     (the "sawtooth": after bit 8·n comes bit 8·(n+1) + 7).
// raw is the unsigned bit pattern, sign-extended from `length` bits when is_signed;
// physical = raw · scale + offset.
//
// insert_signal inverts that: raw = round((physical − offset) / scale) (round half away from
// zero), clamped to the range the signal can hold (so an out-of-range value saturates rather
// than wrapping); NaN inserts raw 0. It raises the frame's dlc to cover the signal.
//
// Pure; specs are checked once by validate_signal (config load time), after which extraction
// is branch-light and cannot read outside the 8 data bytes.

#include <cstdint>
#include <string>

#include "common/result.hpp"
#include "protocol/can_frame.hpp"
#include "protocol/can_signal_spec.hpp"

namespace calstand::protocol {

// length 1..64, start_bit 0..63, the bits inside the 8 bytes of a classic frame, scale ≠ 0
// and finite.
Result<void> validate_signal(const CanSignalSpec& spec);

// Bytes of payload the signal needs: a frame with a smaller dlc does not carry it.
int signal_bytes_needed(const CanSignalSpec& spec);
inline bool signal_fits(const CanFrame& frame, const CanSignalSpec& spec) {
  return frame.dlc >= signal_bytes_needed(spec);
}

uint64_t extract_raw(const CanFrame& frame, const CanSignalSpec& spec);  // unsigned pattern
double extract_signal(const CanFrame& frame, const CanSignalSpec& spec);
void insert_signal(CanFrame& frame, const CanSignalSpec& spec, double physical);

}  // namespace calstand::protocol
