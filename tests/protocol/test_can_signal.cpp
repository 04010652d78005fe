// CAN signal extraction against bit layouts computed by hand from the DBC rules.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "protocol/can_signal.hpp"

namespace calstand::protocol {
namespace {

CanSignalSpec sig(int start, int length, ByteOrder order, bool is_signed, double scale = 1.0,
                  double offset = 0.0) {
  CanSignalSpec s;
  s.start_bit = start;
  s.length = length;
  s.byte_order = order;
  s.is_signed = is_signed;
  s.scale = scale;
  s.offset = offset;
  return s;
}

CanFrame frame(std::initializer_list<uint8_t> bytes) {
  CanFrame f;
  size_t i = 0;
  for (uint8_t b : bytes) f.data[i++] = b;
  f.dlc = static_cast<uint8_t>(bytes.size());
  return f;
}

struct Layout {
  const char* name;
  CanSignalSpec spec;
  CanFrame frame;
  uint64_t raw;  // worked out by hand from the bit picture in the comment
  double physical;
  int bytes_needed;
};

TEST(CanSignal, HandComputedLayouts) {
  const std::vector<Layout> table = {
      // Intel 16 bit at 0: byte0 is the low byte.
      {"intel16@0", sig(0, 16, ByteOrder::little, false), frame({0x34, 0x12}), 0x1234, 4660, 2},
      // Intel 12 bit at 4: raw bits 0..3 = byte0 bits 4..7 (0xB), bits 4..11 = byte1 (0xCD).
      {"intel12@4", sig(4, 12, ByteOrder::little, false), frame({0xBA, 0xCD}), 0xCDB, 0xCDB, 2},
      // Motorola 16 bit, MSB at bit 7: byte0 is the high byte (DBC "7|16@0+").
      {"moto16@7", sig(7, 16, ByteOrder::big, false), frame({0x12, 0x34}), 0x1234, 4660, 2},
      // Motorola 12 bit, MSB at bit 3: raw = byte0 bits 3..0 (0xA), then byte1 bits 7..0 (0xBC).
      {"moto12@3", sig(3, 12, ByteOrder::big, false), frame({0xFA, 0xBC}), 0xABC, 0xABC, 2},
      // Motorola 4 bit, MSB at bit 13 (byte 1, bit 5): bits 13,12,11,10 of byte1 0b00111100.
      {"moto4@13", sig(13, 4, ByteOrder::big, false), frame({0x00, 0x3C}), 0xF, 15, 2},
      // Motorola crossing three bytes: MSB at bit 2 of byte 0, 19 bits: 3 + 8 + 8.
      {"moto19@2", sig(2, 19, ByteOrder::big, false), frame({0x05, 0x55, 0xAA}), 0x555AA, 0x555AA,
       3},
      // Signed Intel 16 bit: 0xFF38 = -200, scale 0.01 → -2.0.
      {"intel s16", sig(16, 16, ByteOrder::little, true, 0.01), frame({0, 0, 0x38, 0xFF}), 0xFF38,
       -2.0, 4},
      // Signed Motorola 8 bit in byte 7: 0x80 = -128, offset 100.
      {"moto s8 @63", sig(63, 8, ByteOrder::big, true, 1.0, 100.0),
       frame({0, 0, 0, 0, 0, 0, 0, 0x80}), 0x80, -28.0, 8},
      // Single bit, Intel bit 9.
      {"bit9", sig(9, 1, ByteOrder::little, false), frame({0x00, 0x02}), 1, 1.0, 2},
      // A full 64-bit Intel signal.
      {"intel64", sig(0, 64, ByteOrder::little, false), frame({0, 0, 0, 0, 0, 0, 0, 0x80}),
       0x8000000000000000ull, 9223372036854775808.0, 8},
      // A full 64-bit Motorola signal: MSB is bit 7 of byte 0.
      {"moto64", sig(7, 64, ByteOrder::big, true),
       frame({0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFE}), 0xFFFFFFFFFFFFFFFEull, -2.0, 8},
  };
  for (const Layout& l : table) {
    ASSERT_TRUE(validate_signal(l.spec).ok()) << l.name;
    EXPECT_EQ(extract_raw(l.frame, l.spec), l.raw) << l.name;
    EXPECT_DOUBLE_EQ(extract_signal(l.frame, l.spec), l.physical) << l.name;
    EXPECT_EQ(signal_bytes_needed(l.spec), l.bytes_needed) << l.name;
    // Writing the decoded value into an empty frame reproduces exactly the signal's bits.
    CanFrame out;
    insert_signal(out, l.spec, l.physical);
    EXPECT_EQ(extract_raw(out, l.spec), l.raw) << l.name;
    EXPECT_EQ(out.dlc, l.bytes_needed) << l.name;
  }
}

TEST(CanSignal, ValidationRejectsSignalsOutsideTheFrame) {
  EXPECT_FALSE(validate_signal(sig(60, 8, ByteOrder::little, false)).ok());
  EXPECT_FALSE(validate_signal(sig(0, 0, ByteOrder::little, false)).ok());
  EXPECT_FALSE(validate_signal(sig(0, 65, ByteOrder::little, false)).ok());
  EXPECT_FALSE(validate_signal(sig(64, 1, ByteOrder::little, false)).ok());
  // Motorola MSB at bit 56 (byte 7, bit 0) has room for one bit only.
  EXPECT_TRUE(validate_signal(sig(56, 1, ByteOrder::big, false)).ok());
  EXPECT_FALSE(validate_signal(sig(56, 2, ByteOrder::big, false)).ok());
  EXPECT_FALSE(validate_signal(sig(0, 8, ByteOrder::little, false, 0.0)).ok());
  EXPECT_FALSE(validate_signal(sig(0, 8, ByteOrder::little, false, NAN)).ok());
}

TEST(CanSignal, InsertRoundsAndClamps) {
  const CanSignalSpec s = sig(0, 8, ByteOrder::little, true, 0.5);
  CanFrame f;
  insert_signal(f, s, 1.26);  // 2.52 → 3 → 1.5
  EXPECT_DOUBLE_EQ(extract_signal(f, s), 1.5);
  insert_signal(f, s, 1e9);  // clamps to 127 · 0.5
  EXPECT_DOUBLE_EQ(extract_signal(f, s), 63.5);
  insert_signal(f, s, -1e9);
  EXPECT_DOUBLE_EQ(extract_signal(f, s), -64.0);
  insert_signal(f, s, NAN);
  EXPECT_DOUBLE_EQ(extract_signal(f, s), 0.0);
  const CanSignalSpec u = sig(8, 4, ByteOrder::little, false);
  insert_signal(f, u, -3.0);
  EXPECT_DOUBLE_EQ(extract_signal(f, u), 0.0);
  insert_signal(f, u, 99.0);
  EXPECT_DOUBLE_EQ(extract_signal(f, u), 15.0);
}

TEST(CanSignal, InsertLeavesNeighbouringBitsAlone) {
  CanFrame f = frame({0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF});
  const CanSignalSpec m = sig(11, 6, ByteOrder::big, false);  // byte1 bits 3..0, byte2 bits 7..6
  insert_signal(f, m, 0.0);
  EXPECT_EQ(f.data[0], 0xFF);
  EXPECT_EQ(f.data[1], 0xF0);
  EXPECT_EQ(f.data[2], 0x3F);
  EXPECT_EQ(f.data[3], 0xFF);
}

// Random signals of every valid shape: insert then extract returns the value.
TEST(CanSignal, RandomRoundTrips) {
  std::mt19937 rng(7);
  int checked = 0;
  while (checked < 5000) {
    CanSignalSpec s = sig(static_cast<int>(rng() % 64), 1 + static_cast<int>(rng() % 32),
                          (rng() & 1) ? ByteOrder::big : ByteOrder::little, rng() & 1,
                          0.001 * (1 + rng() % 100), static_cast<double>(rng() % 10) - 5.0);
    if (!validate_signal(s).ok()) continue;
    const double lo = s.is_signed ? -std::ldexp(1.0, s.length - 1) : 0.0;
    const double span = std::ldexp(1.0, s.length) - 1.0;
    const auto raw = static_cast<double>(std::llround(lo + span * (rng() / 4294967296.0)));
    const double physical = raw * s.scale + s.offset;
    CanFrame f;
    for (auto& b : f.data) b = static_cast<uint8_t>(rng());
    insert_signal(f, s, physical);
    // One raw step is `scale`; the round trip must land on the same step.
    EXPECT_NEAR(extract_signal(f, s), physical, s.scale * 1e-6) << s.start_bit << "/" << s.length;
    ++checked;
  }
}

}  // namespace
}  // namespace calstand::protocol
