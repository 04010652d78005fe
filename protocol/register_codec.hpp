#pragma once
// Modbus register values (docs/configuration.md; register `type`, `word_order`, `scale`) to and
// from the 16-bit words libmodbus reads and writes.
//
// Conventions: a register is a uint16 as libmodbus hands it over (already in host order).
// 32-bit types span two consecutive registers; word_order big = high word at the lower address
// (the Modbus "big-endian" convention), little = low word first. float32 is IEEE 754 binary32
// with the same word ordering. Engineering value = raw · scale (degrees or deg/s per raw unit).
// We do our own 32-bit packing: Debian 12's libmodbus 3.1.6 modbus_set_float_* setters are
// broken (fixed upstream in 3.1.11), and one codec for both directions keeps them in step.
//
// Encoding validates: the raw value of an integer type is round(value / scale) (half away
// from zero) and must fit the type; a float32 raw must be finite and within float range.
// Decoding a float32 that is NaN or infinite is an error too: a device that reports one is
// faulty, and a NaN must never reach a control loop. Coils and discrete inputs are single
// bits, handled by the *_bit helpers; a status word's bits by register_bit.

#include <array>
#include <cstdint>
#include <span>
#include <string>

#include "common/result.hpp"
#include "protocol/register_spec.hpp"

namespace calstand::protocol {

// Up to two registers; count is register_count(type).
struct RegisterWords {
  std::array<uint16_t, 2> words{};
  int count = 1;
};

// 32-bit word packing.
uint32_t join_words(uint16_t first, uint16_t second, WordOrder order);
std::array<uint16_t, 2> split_words(uint32_t value, WordOrder order);

// Engineering value ← registers. `regs` must hold register_count(spec.type) words.
Result<double> decode_register_value(std::span<const uint16_t> regs, const RegisterSpec& spec);
// Engineering value → registers, with validation of the raw value.
Result<RegisterWords> encode_register_value(double value, const RegisterSpec& spec);

// Bit fields of a status word; bit 0 the least significant.
inline bool register_bit(uint16_t word, int bit) {
  return bit >= 0 && bit < 16 && ((word >> bit) & 1u) != 0;
}
inline uint16_t with_register_bit(uint16_t word, int bit, bool on) {
  if (bit < 0 || bit > 15) return word;
  const auto m = static_cast<uint16_t>(1u << bit);
  return on ? static_cast<uint16_t>(word | m) : static_cast<uint16_t>(word & ~m);
}

// Coils and discrete inputs: libmodbus gives one uint8_t (0 or 1) per bit.
inline bool decode_bit(uint8_t value) { return value != 0; }
inline uint8_t encode_bit(bool on) { return on ? 1 : 0; }

std::string to_string(RegisterType type);
std::string to_string(RegisterKind kind);

}  // namespace calstand::protocol
