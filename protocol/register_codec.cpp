#include "protocol/register_codec.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
#include <limits>

namespace calstand::protocol {

namespace {

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

// round(value / scale) checked against [lo, hi].
Result<int64_t> integer_raw(double value, double scale, double lo, double hi, RegisterType t) {
  if (!std::isfinite(value)) return Error{"cannot encode " + number(value) + " as " + to_string(t)};
  if (!std::isfinite(scale) || scale == 0.0) {
    return Error{"register scale " + number(scale) + " is not a finite non-zero number"};
  }
  const double raw = std::round(value / scale);
  if (!(raw >= lo && raw <= hi)) {
    return Error{"value " + number(value) + " at scale " + number(scale) + " is raw " +
                 number(raw) + ", outside the " + to_string(t) + " range " + number(lo) + ".." +
                 number(hi)};
  }
  return static_cast<int64_t>(raw);
}

}  // namespace

uint32_t join_words(uint16_t first, uint16_t second, WordOrder order) {
  return order == WordOrder::big ? (uint32_t{first} << 16) | second
                                 : (uint32_t{second} << 16) | first;
}

std::array<uint16_t, 2> split_words(uint32_t value, WordOrder order) {
  const auto hi = static_cast<uint16_t>(value >> 16);
  const auto lo = static_cast<uint16_t>(value & 0xFFFF);
  return order == WordOrder::big ? std::array<uint16_t, 2>{hi, lo}
                                 : std::array<uint16_t, 2>{lo, hi};
}

Result<double> decode_register_value(std::span<const uint16_t> regs, const RegisterSpec& spec) {
  const int need = register_count(spec.type);
  if (static_cast<int>(regs.size()) < need) {
    return Error{to_string(spec.type) + " at register " + std::to_string(spec.address) + " needs " +
                 std::to_string(need) + " registers, got " + std::to_string(regs.size())};
  }
  double raw = 0.0;
  switch (spec.type) {
    case RegisterType::int16:
      raw = static_cast<int16_t>(regs[0]);
      break;
    case RegisterType::uint16:
      raw = regs[0];
      break;
    case RegisterType::int32:
      raw = static_cast<int32_t>(join_words(regs[0], regs[1], spec.word_order));
      break;
    case RegisterType::uint32:
      raw = join_words(regs[0], regs[1], spec.word_order);
      break;
    case RegisterType::float32: {
      const float f = std::bit_cast<float>(join_words(regs[0], regs[1], spec.word_order));
      if (!std::isfinite(f)) {
        return Error{"float32 at register " + std::to_string(spec.address) + " reads " + number(f)};
      }
      raw = f;
      break;
    }
  }
  return raw * spec.scale;
}

Result<RegisterWords> encode_register_value(double value, const RegisterSpec& spec) {
  RegisterWords out;
  out.count = register_count(spec.type);
  switch (spec.type) {
    case RegisterType::int16: {
      auto r = integer_raw(value, spec.scale, -32768.0, 32767.0, spec.type);
      if (!r) return r.error();
      out.words[0] = static_cast<uint16_t>(static_cast<int16_t>(*r));
      break;
    }
    case RegisterType::uint16: {
      auto r = integer_raw(value, spec.scale, 0.0, 65535.0, spec.type);
      if (!r) return r.error();
      out.words[0] = static_cast<uint16_t>(*r);
      break;
    }
    case RegisterType::int32: {
      auto r = integer_raw(value, spec.scale, -2147483648.0, 2147483647.0, spec.type);
      if (!r) return r.error();
      out.words = split_words(static_cast<uint32_t>(static_cast<int32_t>(*r)), spec.word_order);
      break;
    }
    case RegisterType::uint32: {
      auto r = integer_raw(value, spec.scale, 0.0, 4294967295.0, spec.type);
      if (!r) return r.error();
      out.words = split_words(static_cast<uint32_t>(*r), spec.word_order);
      break;
    }
    case RegisterType::float32: {
      if (!std::isfinite(spec.scale) || spec.scale == 0.0) {
        return Error{"register scale " + number(spec.scale) + " is not a finite non-zero number"};
      }
      double raw = value / spec.scale;
      constexpr double kMax = std::numeric_limits<float>::max();
      // Values a rounding step above FLT_MAX (a decoded FLT_MAX times scale over scale) are
      // taken as FLT_MAX; anything further out does not fit.
      if (!std::isfinite(raw) || std::fabs(raw) > kMax * (1.0 + 1e-7)) {
        return Error{"cannot encode " + number(value) + " as float32"};
      }
      raw = std::clamp(raw, -kMax, kMax);
      out.words = split_words(std::bit_cast<uint32_t>(static_cast<float>(raw)), spec.word_order);
      break;
    }
  }
  return out;
}

std::string to_string(RegisterType type) {
  switch (type) {
    case RegisterType::int16:
      return "int16";
    case RegisterType::uint16:
      return "uint16";
    case RegisterType::int32:
      return "int32";
    case RegisterType::uint32:
      return "uint32";
    case RegisterType::float32:
      return "float32";
  }
  return "?";
}

std::string to_string(RegisterKind kind) {
  switch (kind) {
    case RegisterKind::holding:
      return "holding";
    case RegisterKind::input:
      return "input";
    case RegisterKind::coil:
      return "coil";
    case RegisterKind::discrete_input:
      return "discrete_input";
  }
  return "?";
}

}  // namespace calstand::protocol
