// SlcanImu over a pseudo-terminal: the test plays the SLCAN adapter on the pty master, the
// driver opens the slave path exactly as it would open /dev/ttyACM0. Frames are written as
// text built here by hand (not with the encoder under test); garbage, truncated lines and
// lost frames are mixed in. A second test has python-can's slcan interface write the frames.
#include <gtest/gtest.h>

#include <boost/asio/io_context.hpp>
#include <cstdio>
#include <thread>

#include "drivers/byte_stream.hpp"
#include "drivers/slcan_imu.hpp"
#include "pty_helpers.hpp"
#include "run_until.hpp"

namespace calstand::drivers {
namespace {

using protocol::ByteOrder;
using protocol::CanSignalSpec;
using protocol::Quantity;
using testing::run_until;

constexpr uint32_t kAccId = 0x100;
constexpr uint32_t kGyroId = 0x18FF0101;  // extended

CanSignalSpec sig(Quantity q, uint32_t id, bool ext, int start, int len, ByteOrder o, bool s,
                  double scale) {
  CanSignalSpec c;
  c.quantity = q;
  c.frame_id = id;
  c.extended = ext;
  c.start_bit = start;
  c.length = len;
  c.byte_order = o;
  c.is_signed = s;
  c.scale = scale;
  return c;
}

// acc: Intel int16 in a standard frame; gyro: Motorola int16 and an 8-bit counter in an
// extended frame, which completes the sample.
std::vector<CanSignalSpec> signal_map() {
  return {sig(Quantity::acc_x, kAccId, false, 0, 16, ByteOrder::little, true, 0.001),
          sig(Quantity::acc_y, kAccId, false, 16, 16, ByteOrder::little, true, 0.001),
          sig(Quantity::acc_z, kAccId, false, 32, 16, ByteOrder::little, true, 0.001),
          sig(Quantity::gyro_x, kGyroId, true, 7, 16, ByteOrder::big, true, 1e-4),
          sig(Quantity::gyro_y, kGyroId, true, 23, 16, ByteOrder::big, true, 1e-4),
          sig(Quantity::gyro_z, kGyroId, true, 39, 16, ByteOrder::big, true, 1e-4),
          sig(Quantity::counter, kGyroId, true, 55, 8, ByteOrder::big, false, 1.0)};
}

config::ImuConfig imu_config(const std::string& device) {
  config::ImuConfig c;
  c.transport = config::ImuTransport::slcan;
  c.device = device;
  c.baud = 115200;
  c.can_bitrate = 500000;
  c.sample_frame = kGyroId;
  return c;
}

// The truth of sample k, in raw units.
struct Raw {
  int16_t acc[3], gyro[3];
  uint8_t counter;
};
Raw truth(int k) {
  return {{static_cast<int16_t>(1000 + k), static_cast<int16_t>(-2000 - k), 9810},
          {static_cast<int16_t>(k - 50), 7, -3},
          static_cast<uint8_t>(k % 256)};
}

std::string hex_bytes(const std::vector<uint8_t>& b) {
  std::string s;
  char buf[4];
  for (uint8_t v : b) {
    std::snprintf(buf, sizeof buf, "%02X", v);
    s += buf;
  }
  return s;
}

std::string acc_line(const Raw& r) {
  std::vector<uint8_t> b;
  for (int16_t v : r.acc) {
    b.push_back(static_cast<uint8_t>(v & 0xFF));  // Intel: low byte first
    b.push_back(static_cast<uint8_t>((v >> 8) & 0xFF));
  }
  return "t1006" + hex_bytes(b) + "\r";
}

std::string gyro_line(const Raw& r) {
  std::vector<uint8_t> b;
  for (int16_t v : r.gyro) {
    b.push_back(static_cast<uint8_t>((v >> 8) & 0xFF));  // Motorola: high byte first
    b.push_back(static_cast<uint8_t>(v & 0xFF));
  }
  b.push_back(r.counter);
  return "T18FF01017" + hex_bytes(b) + "\r";
}

void expect_sample_is(const ImuSample& s, int k) {
  const Raw r = truth(k);
  // Exact up to the double rounding of raw · scale.
  EXPECT_NEAR(s.acc_mps2.x(), r.acc[0] * 0.001, 1e-12) << k;
  EXPECT_NEAR(s.acc_mps2.y(), r.acc[1] * 0.001, 1e-12) << k;
  EXPECT_NEAR(s.acc_mps2.z(), r.acc[2] * 0.001, 1e-12) << k;
  EXPECT_NEAR(s.gyro_radps.x(), r.gyro[0] * 1e-4, 1e-15) << k;
  EXPECT_NEAR(s.gyro_radps.y(), r.gyro[1] * 1e-4, 1e-15) << k;
  EXPECT_NEAR(s.gyro_radps.z(), r.gyro[2] * 1e-4, 1e-15) << k;
  ASSERT_TRUE(s.counter.has_value());
  EXPECT_EQ(*s.counter, r.counter);
}

TEST(SlcanImu, DecodesAStreamWithGarbageTruncationAndLoss) {
  testing::OpenPty pty;
  ASSERT_TRUE(pty.ok());
  boost::asio::io_context io;
  SlcanImu imu(imu_config(pty.slave_path()), signal_map());
  std::vector<ImuSample> samples;
  std::vector<std::string> errors;
  const int64_t t_before = monotonic_ns();
  auto ok = imu.start(
      io, [&](const ImuSample& s) { samples.push_back(s); },
      [&](const Error& e) { errors.push_back(e.message); });
  ASSERT_TRUE(ok.ok()) << ok.error().message;
  run_until(
      io, [] { return false; }, std::chrono::seconds(0));
  io.run_for(std::chrono::milliseconds(50));
  // The host commands, in order: close, 500 kbit/s, open.
  EXPECT_EQ(pty.read_some(7, std::chrono::seconds(5)), "C\rS6\rO\r");

  std::string stream = "V1013\r";  // a version reply nobody asked for: an unknown line
  std::vector<int> expected;
  for (int k = 0; k < 200; ++k) {
    const Raw r = truth(k);
    if (k >= 50 && k <= 52) continue;  // three samples lost on the bus
    if (k == 100) {
      stream += acc_line(r).substr(0, 9) + "\r";  // truncated acc frame: sample 100 incomplete
    } else {
      stream += acc_line(r);
    }
    if (k == 150) stream += "xx\r";
    stream += gyro_line(r);
    if (k != 100) expected.push_back(k);
  }
  std::thread writer([&] { pty.write_all(stream); });
  run_until(io, [&] { return samples.size() >= expected.size(); });
  writer.join();
  const int64_t t_after = monotonic_ns();

  ASSERT_EQ(samples.size(), expected.size());
  for (size_t i = 0; i < samples.size(); ++i) {
    expect_sample_is(samples[i], expected[i]);
    EXPECT_GE(samples[i].t_ns, t_before);
    EXPECT_LE(samples[i].t_ns, t_after);
    if (i > 0) {
      EXPECT_GE(samples[i].t_ns, samples[i - 1].t_ns);
    }
  }
  const ImuStats st = imu.stats();
  EXPECT_EQ(st.samples, expected.size());
  EXPECT_EQ(st.frames, 2u * 197u - 1u);  // 197 samples on the bus, one acc frame truncated
  EXPECT_EQ(st.errors, 3u);              // V1013, the truncated line, xx
  EXPECT_EQ(st.lost, 4u);                // 50–52 by the counter, 100 incomplete
  EXPECT_TRUE(errors.empty());
  imu.stop();
}

TEST(SlcanImu, ReportsALostLineAndStopsQuietly) {
  testing::OpenPty pty;
  ASSERT_TRUE(pty.ok());
  boost::asio::io_context io;
  SlcanImu imu(imu_config(pty.slave_path()), signal_map());
  int samples = 0;
  std::vector<std::string> errors;
  ASSERT_TRUE(imu.start(
                     io, [&](const ImuSample&) { ++samples; },
                     [&](const Error& e) { errors.push_back(e.message); })
                  .ok());
  pty.close_slave();
  pty.write_all(acc_line(truth(1)) + gyro_line(truth(1)));
  run_until(io, [&] { return samples == 1; });
  pty.close_master();  // the adapter is unplugged
  run_until(io, [&] { return !errors.empty(); });
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_NE(errors[0].find(pty.slave_path()), std::string::npos) << errors[0];
  imu.stop();
  EXPECT_EQ(samples, 1);
}

TEST(SlcanImu, NoCallbackAfterStopInsideAHandler) {
  testing::OpenPty pty;
  ASSERT_TRUE(pty.ok());
  boost::asio::io_context io;
  SlcanImu imu(imu_config(pty.slave_path()), signal_map());
  int samples = 0;
  ASSERT_TRUE(imu.start(
                     io,
                     [&](const ImuSample&) {
                       if (++samples == 5) imu.stop();
                     },
                     [](const Error&) {})
                  .ok());
  std::string stream;
  for (int k = 0; k < 20; ++k) stream += acc_line(truth(k)) + gyro_line(truth(k));
  pty.write_all(stream);  // 20 samples, most of them in one read
  run_until(io, [&] { return samples >= 5; });
  io.run_for(std::chrono::milliseconds(100));
  EXPECT_EQ(samples, 5);
}

TEST(SlcanImu, RejectsAMapWithoutTheSixAxes) {
  auto m = signal_map();
  m.erase(m.begin() + 4);  // no gyro_y
  EXPECT_THROW(SlcanImu(imu_config("/dev/null"), m), std::invalid_argument);
}

TEST(SlcanImu, StartFailsClearlyOnAMissingDeviceOrBitrate) {
  boost::asio::io_context io;
  SlcanImu imu(imu_config("/nonexistent/tty"), signal_map());
  auto r = imu.start(
      io, [](const ImuSample&) {}, [](const Error&) {});
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("/nonexistent/tty"), std::string::npos) << r.error().message;
  auto cfg = imu_config("/dev/null");
  cfg.can_bitrate = 333000;
  SlcanImu bad(cfg, signal_map());
  auto b = bad.start(
      io, [](const ImuSample&) {}, [](const Error&) {});
  ASSERT_FALSE(b.ok());
  EXPECT_NE(b.error().message.find("333000"), std::string::npos);
}

// python-can's slcan interface (the host side of an adapter) writes the frames into one end
// of a socat pty pair; the driver reads the other. python-can's own "C", "S6", "O" commands
// reach the driver as lines an adapter would not send and are skipped.
TEST(SlcanImu, ReadsFramesWrittenByPythonCan) {
  testing::SocatPair pair("slcan");
  ASSERT_TRUE(pair.ready());
  boost::asio::io_context io;
  SlcanImu imu(imu_config(pair.b()), signal_map());
  std::vector<ImuSample> samples;
  ASSERT_TRUE(imu.start(
                     io, [&](const ImuSample& s) { samples.push_back(s); }, [](const Error&) {})
                  .ok());
  constexpr int kSamples = 300;
  testing::ChildProcess writer({"/usr/bin/python3",
                                CALSTAND_SOURCE_DIR "/tests/drivers/slcan_writer.py", pair.a(),
                                std::to_string(kSamples), "0"});
  run_until(
      io, [&] { return samples.size() >= static_cast<size_t>(kSamples); },
      std::chrono::seconds(30));
  ASSERT_EQ(writer.wait_exit(std::chrono::seconds(10)), 0);
  ASSERT_EQ(samples.size(), static_cast<size_t>(kSamples));
  for (int k = 0; k < kSamples; ++k) expect_sample_is(samples[static_cast<size_t>(k)], k);
  EXPECT_EQ(imu.stats().lost, 0u);
  imu.stop();
}

}  // namespace
}  // namespace calstand::drivers
