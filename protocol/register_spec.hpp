#pragma once
// How one value sits in a Modbus register map (docs/configuration.md): which table, which address,
// which binary type, which word order, and the engineering scale (degrees or deg/s per raw unit).

#include <cstdint>

namespace calstand::protocol {

enum class RegisterKind { holding, input, coil, discrete_input };
enum class RegisterType { int16, uint16, int32, uint32, float32 };
enum class WordOrder { big, little };  // big = high word at the lower address

struct RegisterSpec {
  uint16_t address = 0;
  RegisterKind kind = RegisterKind::holding;
  RegisterType type = RegisterType::uint16;
  WordOrder word_order = WordOrder::big;
  double scale = 1.0;  // engineering value = raw · scale
};

inline int register_count(RegisterType t) {
  return (t == RegisterType::int16 || t == RegisterType::uint16) ? 1 : 2;
}

}  // namespace calstand::protocol
