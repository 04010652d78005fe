// Modbus register values: known bit patterns (IEEE 754 by hand), word orders, validation.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "protocol/register_codec.hpp"

namespace calstand::protocol {
namespace {

RegisterSpec spec(RegisterType t, WordOrder o = WordOrder::big, double scale = 1.0) {
  RegisterSpec s;
  s.address = 100;
  s.type = t;
  s.word_order = o;
  s.scale = scale;
  return s;
}

struct Known {
  const char* name;
  RegisterSpec spec;
  std::vector<uint16_t> regs;
  double value;
};

TEST(RegisterCodec, KnownPatterns) {
  const std::vector<Known> table = {
      {"int16 -1", spec(RegisterType::int16), {0xFFFF}, -1.0},
      {"int16 scaled", spec(RegisterType::int16, WordOrder::big, 0.01), {0xF830}, -20.0},
      {"uint16 max", spec(RegisterType::uint16), {0xFFFF}, 65535.0},
      {"int32 big", spec(RegisterType::int32), {0xFFFE, 0x7960}, -100000.0},
      {"int32 little", spec(RegisterType::int32, WordOrder::little), {0x7960, 0xFFFE}, -100000.0},
      {"int32 counts",
       spec(RegisterType::int32, WordOrder::little, 360.0 / 1048576.0),
       {0x0000, 0x0004},
       90.0},  // low word first: 0x00040000 = 2^18 counts · 360/2^20 = 90°
      {"uint32 big", spec(RegisterType::uint32), {0x8000, 0x0001}, 2147483649.0},
      // 1.5f = 0x3FC00000, −90.25f = 0xC2B48000.
      {"float big", spec(RegisterType::float32), {0x3FC0, 0x0000}, 1.5},
      {"float little", spec(RegisterType::float32, WordOrder::little), {0x8000, 0xC2B4}, -90.25},
  };
  for (const Known& k : table) {
    auto v = decode_register_value(k.regs, k.spec);
    ASSERT_TRUE(v.ok()) << k.name << ": " << v.error().message;
    EXPECT_DOUBLE_EQ(*v, k.value) << k.name;
    auto w = encode_register_value(k.value, k.spec);
    ASSERT_TRUE(w.ok()) << k.name << ": " << w.error().message;
    ASSERT_EQ(w->count, static_cast<int>(k.regs.size())) << k.name;
    for (size_t i = 0; i < k.regs.size(); ++i) EXPECT_EQ(w->words[i], k.regs[i]) << k.name;
  }
}

TEST(RegisterCodec, EncodeRejectsRawValuesOutsideTheType) {
  EXPECT_FALSE(encode_register_value(32768.0, spec(RegisterType::int16)).ok());
  EXPECT_TRUE(encode_register_value(32767.4, spec(RegisterType::int16)).ok());
  EXPECT_FALSE(encode_register_value(-0.6, spec(RegisterType::uint16)).ok());
  EXPECT_FALSE(encode_register_value(4294967296.0, spec(RegisterType::uint32)).ok());
  EXPECT_FALSE(encode_register_value(30.0, spec(RegisterType::int16, WordOrder::big, 0.0001)).ok());
  EXPECT_FALSE(encode_register_value(NAN, spec(RegisterType::int32)).ok());
  EXPECT_FALSE(encode_register_value(INFINITY, spec(RegisterType::float32)).ok());
  EXPECT_FALSE(encode_register_value(1e300, spec(RegisterType::float32)).ok());
  EXPECT_FALSE(encode_register_value(1.0, spec(RegisterType::int32, WordOrder::big, 0.0)).ok());
  auto e = encode_register_value(40000.0, spec(RegisterType::int16));
  ASSERT_FALSE(e.ok());
  EXPECT_NE(e.error().message.find("int16"), std::string::npos) << e.error().message;
}

TEST(RegisterCodec, DecodeRejectsNonFiniteFloatsAndShortInput) {
  // 0x7FC00000 is a quiet NaN, 0x7F800000 +inf.
  EXPECT_FALSE(
      decode_register_value(std::vector<uint16_t>{0x7FC0, 0}, spec(RegisterType::float32)).ok());
  EXPECT_FALSE(
      decode_register_value(std::vector<uint16_t>{0x7F80, 0}, spec(RegisterType::float32)).ok());
  EXPECT_FALSE(
      decode_register_value(std::vector<uint16_t>{0x0001}, spec(RegisterType::int32)).ok());
}

TEST(RegisterCodec, RoundTripsRandomValues) {
  std::mt19937 rng(3);
  const RegisterType types[] = {RegisterType::int16, RegisterType::uint16, RegisterType::int32,
                                RegisterType::uint32, RegisterType::float32};
  for (int i = 0; i < 5000; ++i) {
    const RegisterSpec s = spec(types[rng() % 5], (rng() & 1) ? WordOrder::big : WordOrder::little,
                                0.001 * (1 + rng() % 50));
    const std::array<uint16_t, 2> regs = {static_cast<uint16_t>(rng()),
                                          static_cast<uint16_t>(rng())};
    auto v = decode_register_value(regs, s);
    if (!v.ok()) continue;  // a NaN/inf float pattern
    auto w = encode_register_value(*v, s);
    ASSERT_TRUE(w.ok()) << w.error().message;
    // The decoded value re-encodes to the very same registers.
    for (int k = 0; k < w->count; ++k)
      EXPECT_EQ(w->words[static_cast<size_t>(k)], regs[static_cast<size_t>(k)]);
  }
}

TEST(RegisterCodec, Bits) {
  EXPECT_TRUE(register_bit(0x0004, 2));
  EXPECT_FALSE(register_bit(0x0004, 1));
  EXPECT_FALSE(register_bit(0xFFFF, 16));
  EXPECT_FALSE(register_bit(0xFFFF, -1));
  EXPECT_EQ(with_register_bit(0x0000, 15, true), 0x8000);
  EXPECT_EQ(with_register_bit(0xFFFF, 0, false), 0xFFFE);
  EXPECT_TRUE(decode_bit(encode_bit(true)));
  EXPECT_FALSE(decode_bit(encode_bit(false)));
  EXPECT_EQ(join_words(0x1234, 0x5678, WordOrder::big), 0x12345678u);
  EXPECT_EQ(join_words(0x1234, 0x5678, WordOrder::little), 0x56781234u);
}

}  // namespace
}  // namespace calstand::protocol
