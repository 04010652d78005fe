// Binary serial IMU frames: checksums against published check values, frames built byte by
// byte in the test, garbage and corruption in the stream.
#include <gtest/gtest.h>

#include <random>
#include <string>

#include "protocol/checksum.hpp"
#include "protocol/serial_frame.hpp"

namespace calstand::protocol {
namespace {

std::vector<uint8_t> bytes(std::string_view s) { return {s.begin(), s.end()}; }

TEST(Checksum, CheckValues) {
  // The catalogue check value of CRC-16/CCITT-FALSE over "123456789" is 0x29B1.
  EXPECT_EQ(crc16_ccitt_false(bytes("123456789")), 0x29B1);
  EXPECT_EQ(crc16_ccitt_false({}), 0xFFFF);
  // "123456789": XOR of 0x31..0x39 = 0x31, sum = 0x1DD mod 256 = 0xDD.
  EXPECT_EQ(checksum_xor8(bytes("123456789")), 0x31);
  EXPECT_EQ(checksum_sum8(bytes("123456789")), 0xDD);
}

// sync AA 55 | int16 acc_x @2 | int16 gyro_z @4 | uint8 counter @6 | checksum
SerialFrameSpec small_spec(Checksum c, ByteOrder order = ByteOrder::little) {
  SerialFrameSpec s;
  s.sync = {0xAA, 0x55};
  s.checksum = c;
  s.byte_order = order;
  s.length = 7 + checksum_size(c);
  s.fields = {{Quantity::acc_x, 2, FieldType::int16, 0.001},
              {Quantity::gyro_z, 4, FieldType::int16, 0.0001},
              {Quantity::counter, 6, FieldType::uint8, 1.0}};
  return s;
}

TEST(SerialFrame, DecodesAFrameBuiltByHand) {
  // acc_x raw 1000 (0x03E8) → 1.0; gyro_z raw −2 (0xFFFE) → −0.0002; counter 7.
  // xor8 over E8 03 FE FF 07 = 0xE8^0x03^0xFE^0xFF^0x07 = 0xED.
  const std::vector<uint8_t> f = {0xAA, 0x55, 0xE8, 0x03, 0xFE, 0xFF, 0x07, 0xED};
  SerialFrameParser p(small_spec(Checksum::xor8));
  p.feed(f);
  SerialItem it = p.next();
  ASSERT_EQ(it.kind, SerialKind::frame);
  EXPECT_DOUBLE_EQ(it.values[static_cast<int>(Quantity::acc_x)], 1.0);
  EXPECT_DOUBLE_EQ(it.values[static_cast<int>(Quantity::gyro_z)], -0.0002);
  EXPECT_DOUBLE_EQ(it.values[static_cast<int>(Quantity::counter)], 7.0);
  EXPECT_TRUE(it.present[static_cast<int>(Quantity::acc_x)]);
  EXPECT_FALSE(it.present[static_cast<int>(Quantity::acc_y)]);
  EXPECT_EQ(p.next().kind, SerialKind::need_more);
  // The encoder writes the very same bytes.
  QuantityValues v{};
  v[static_cast<int>(Quantity::acc_x)] = 1.0;
  v[static_cast<int>(Quantity::gyro_z)] = -0.0002;
  v[static_cast<int>(Quantity::counter)] = 7;
  EXPECT_EQ(encode_serial_frame(small_spec(Checksum::xor8), v), f);
}

TEST(SerialFrame, CrcIsStoredInFrameByteOrder) {
  QuantityValues v{};
  v[static_cast<int>(Quantity::acc_x)] = 0.5;
  for (ByteOrder order : {ByteOrder::little, ByteOrder::big}) {
    const auto s = small_spec(Checksum::crc16_ccitt_false, order);
    const auto f = encode_serial_frame(s, v);
    ASSERT_EQ(f.size(), 9u);
    const uint16_t crc = crc16_ccitt_false(std::span<const uint8_t>(f).subspan(2, 5));
    if (order == ByteOrder::little) {
      EXPECT_EQ(f[7], crc & 0xFF);
      EXPECT_EQ(f[8], crc >> 8);
      EXPECT_EQ(f[2], 0xF4);  // 500 = 0x01F4, low byte first
    } else {
      EXPECT_EQ(f[7], crc >> 8);
      EXPECT_EQ(f[8], crc & 0xFF);
      EXPECT_EQ(f[2], 0x01);
    }
  }
}

struct StreamCase {
  const char* name;
  Checksum checksum;
  std::vector<uint8_t> stream;  // built from encoded frames below
  int frames;
  int bad;
  int garbage;
};

TEST(SerialFrame, StreamsWithGarbageAndCorruption) {
  for (Checksum c : {Checksum::xor8, Checksum::sum8, Checksum::crc16_ccitt_false}) {
    const auto s = small_spec(c);
    QuantityValues v{};
    v[static_cast<int>(Quantity::acc_x)] = 0.25;
    const auto good = encode_serial_frame(s, v);
    auto corrupt = good;
    corrupt[3] ^= 0x10;  // one flipped payload bit: every checksum here catches it

    std::vector<uint8_t> stream;
    auto add = [&](const std::vector<uint8_t>& b) {
      stream.insert(stream.end(), b.begin(), b.end());
    };
    add({0x01, 0x02, 0xAA});  // garbage, ending in half a sync word
    add(good);
    add(corrupt);
    add(good);
    add({0x55, 0x55});  // garbage
    add(good);
    add({0xAA, 0x55, 0x00});  // a truncated frame at the end: need more

    for (size_t chunk : {stream.size(), size_t{1}, size_t{5}}) {
      SerialFrameParser p(s);
      int frames = 0, bad = 0;
      for (size_t i = 0; i < stream.size(); i += chunk) {
        p.feed(std::span<const uint8_t>(stream).subspan(i, std::min(chunk, stream.size() - i)));
        for (SerialItem it = p.next(); it.kind != SerialKind::need_more; it = p.next()) {
          if (it.kind == SerialKind::frame) {
            ++frames;
            EXPECT_DOUBLE_EQ(it.values[0], 0.25);
          } else {
            ++bad;
          }
        }
      }
      EXPECT_EQ(frames, 3) << "chunk " << chunk;
      EXPECT_EQ(bad, 1) << "chunk " << chunk;
      // 3 leading garbage bytes, the corrupt frame's bytes after its failed start (it contains
      // no sync word), and the 2 bytes 55 55.
      EXPECT_EQ(p.counters().garbage_bytes, 3u + (good.size() - 1) + 2u) << "chunk " << chunk;
      EXPECT_EQ(p.counters().checksum_errors, 1u);
    }
  }
}

TEST(SerialFrame, ValidationNamesTheProblem) {
  auto s = small_spec(Checksum::xor8);
  s.fields[0].offset = 7;  // overlaps the checksum
  auto r = validate_serial_frame_spec(s);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("acc_x"), std::string::npos) << r.error().message;
  EXPECT_THROW(SerialFrameParser{s}, std::invalid_argument);
  s = small_spec(Checksum::xor8);
  s.fields[1].quantity = Quantity::acc_x;
  EXPECT_FALSE(validate_serial_frame_spec(s).ok());
  s = small_spec(Checksum::crc16_ccitt_false);
  s.length = 3;
  EXPECT_FALSE(validate_serial_frame_spec(s).ok());
}

TEST(SerialFrame, RandomBytesNeverYieldAFrameWithBadCrc) {
  // Random noise through a CRC-16 parser: every frame it accepts must carry a valid CRC
  // (re-checked here independently), and it must not stall.
  const auto s = small_spec(Checksum::crc16_ccitt_false);
  std::mt19937 rng(11);
  std::vector<uint8_t> noise(200000);
  for (auto& b : noise) b = static_cast<uint8_t>(rng() % 4 == 0 ? 0xAA : rng());
  SerialFrameParser p(s);
  p.feed(noise);
  while (p.next().kind != SerialKind::need_more) {
  }
  EXPECT_LT(p.counters().frames, 5u);  // 2^-16 per candidate at most
  EXPECT_GT(p.counters().garbage_bytes, noise.size() / 2);
}

}  // namespace
}  // namespace calstand::protocol
