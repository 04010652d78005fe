// SerialImu over a pseudo-terminal with the binary frames of docs/configuration.md, built byte by
// byte here (CRC-16/CCITT-FALSE computed bit by bit in the test, not with the parser's table), with
// corrupted frames, garbage and a lost frame in the stream.
#include <gtest/gtest.h>

#include <boost/asio/io_context.hpp>
#include <cstring>
#include <thread>

#include "drivers/serial_imu.hpp"
#include "pty_helpers.hpp"
#include "run_until.hpp"

namespace calstand::drivers {
namespace {

using protocol::FieldType;
using protocol::Quantity;
using testing::run_until;

// sync A5 5A | float32 acc x,y,z @2,6,10 | int32 gyro x,y,z @14,18,22 (µrad/s) |
// uint16 counter @26 | crc16 @28 (big-endian frame)  → 30 bytes.
config::ImuConfig serial_imu_config(const std::string& device) {
  protocol::SerialFrameSpec f;
  f.sync = {0xA5, 0x5A};
  f.length = 30;
  f.checksum = protocol::Checksum::crc16_ccitt_false;
  f.byte_order = protocol::ByteOrder::big;
  f.fields = {{Quantity::acc_x, 2, FieldType::float32, 1.0},
              {Quantity::acc_y, 6, FieldType::float32, 1.0},
              {Quantity::acc_z, 10, FieldType::float32, 1.0},
              {Quantity::gyro_x, 14, FieldType::int32, 1e-6},
              {Quantity::gyro_y, 18, FieldType::int32, 1e-6},
              {Quantity::gyro_z, 22, FieldType::int32, 1e-6},
              {Quantity::counter, 26, FieldType::uint16, 1.0}};
  config::ImuConfig c;
  c.transport = config::ImuTransport::serial;
  c.device = device;
  c.baud = 460800;
  c.serial_frame = f;
  return c;
}

uint16_t crc_bitwise(const uint8_t* p, size_t n) {
  uint16_t crc = 0xFFFF;
  for (size_t i = 0; i < n; ++i) {
    crc ^= static_cast<uint16_t>(p[i] << 8);
    for (int b = 0; b < 8; ++b)
      crc = (crc & 0x8000) ? static_cast<uint16_t>((crc << 1) ^ 0x1021)
                           : static_cast<uint16_t>(crc << 1);
  }
  return crc;
}

void put_be32(std::string& s, uint32_t v) {
  for (int i = 3; i >= 0; --i) s.push_back(static_cast<char>((v >> (8 * i)) & 0xFF));
}

float acc_truth(int k, int axis) {
  return 0.5f * static_cast<float>(axis) - 0.001f * static_cast<float>(k);
}
int32_t gyro_truth(int k, int axis) { return 1000 * axis - 37 * k; }

std::string frame(int k) {
  std::string s = "\xA5\x5A";
  for (int a = 0; a < 3; ++a) {
    uint32_t bits;
    const float v = acc_truth(k, a);
    std::memcpy(&bits, &v, 4);
    put_be32(s, bits);
  }
  for (int a = 0; a < 3; ++a) put_be32(s, static_cast<uint32_t>(gyro_truth(k, a)));
  s.push_back(static_cast<char>((k >> 8) & 0xFF));
  s.push_back(static_cast<char>(k & 0xFF));
  const uint16_t crc = crc_bitwise(reinterpret_cast<const uint8_t*>(s.data()) + 2, s.size() - 2);
  s.push_back(static_cast<char>(crc >> 8));
  s.push_back(static_cast<char>(crc & 0xFF));
  return s;
}

TEST(SerialImu, DecodesFramesThroughCorruptionAndGarbage) {
  testing::OpenPty pty;
  ASSERT_TRUE(pty.ok());
  boost::asio::io_context io;
  SerialImu imu(serial_imu_config(pty.slave_path()));
  std::vector<ImuSample> samples;
  ASSERT_TRUE(imu.start(
                     io, [&](const ImuSample& s) { samples.push_back(s); }, [](const Error&) {})
                  .ok());

  std::string stream = std::string("\x5A\xA5\x00\x13", 4) + frame(0).substr(7);  // joined mid-frame
  std::vector<int> expected;
  for (int k = 0; k < 300; ++k) {
    if (k == 40) continue;  // lost on the line
    std::string f = frame(k);
    if (k % 50 == 7) {
      f[20] ^= 0x01;  // one bit flipped in gyro_y: the CRC must catch it
    } else {
      expected.push_back(k);
    }
    stream += f;
    if (k == 100) stream += "\xA5\x5A\xA5";  // a false sync start
  }
  std::thread writer([&] { pty.write_all(stream); });
  run_until(io, [&] { return samples.size() >= expected.size(); });
  writer.join();
  io.run_for(std::chrono::milliseconds(50));

  ASSERT_EQ(samples.size(), expected.size());
  for (size_t i = 0; i < samples.size(); ++i) {
    const int k = expected[i];
    for (int a = 0; a < 3; ++a) {
      EXPECT_EQ(samples[i].acc_mps2[a], static_cast<double>(acc_truth(k, a)))
          << k;  // float32 exact
      EXPECT_NEAR(samples[i].gyro_radps[a], gyro_truth(k, a) * 1e-6, 1e-15) << k;
    }
    EXPECT_EQ(samples[i].counter, static_cast<uint32_t>(k));
  }
  const ImuStats st = imu.stats();
  // k = 7, 57, …, 257 corrupted, plus the false sync after 100: the parser locks onto it,
  // the "frame" it starts fails its CRC, and the search resumes one byte on.
  EXPECT_EQ(st.errors, 7u);
  // Lost by the counter: 40 on the line plus the six corrupted frames.
  EXPECT_EQ(st.lost, 7u);
  imu.stop();
}

TEST(SerialImu, RejectsAFrameWithoutTheSixAxes) {
  auto c = serial_imu_config("/dev/null");
  c.serial_frame->fields.pop_back();
  c.serial_frame->fields.erase(c.serial_frame->fields.begin());
  EXPECT_THROW(SerialImu{c}, std::invalid_argument);
  auto none = serial_imu_config("/dev/null");
  none.serial_frame.reset();
  EXPECT_THROW(SerialImu{none}, std::invalid_argument);
}

}  // namespace
}  // namespace calstand::drivers
