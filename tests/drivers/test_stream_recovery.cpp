// What a real line does that a clean test stream does not: single-turn encoders that wrap
// (EncoderUnwrap), old bytes arriving in a burst after the open and an IMU that falls silent
// (RateMeter), and bytes that waited in the line before the open (open_serial_fd).
// Synthetic arrivals are built by the test with a seeded jitter; no wall clock is asserted.

#include <gtest/gtest.h>

#include <boost/asio/io_context.hpp>
#include <cmath>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "drivers/encoder_unwrap.hpp"
#include "drivers/imu_common.hpp"
#include "drivers/serial_port.hpp"
#include "drivers/slcan_imu.hpp"
#include "pty_helpers.hpp"

namespace calstand::drivers {
namespace {

double wrap360(double a) {
  double w = std::fmod(a, 360.0);
  return w < 0 ? w + 360.0 : w;
}

TEST(EncoderUnwrap, FollowsAContinuousAngleThroughManyTurnsBothWays) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> step(-170.0, 170.0);  // under half a turn per read
  EncoderUnwrap u(360.0, 0, 0, true);
  double truth = 123.0;
  EXPECT_NEAR(u.unwrap(wrap360(truth)), truth, 1e-9);  // the first read: in [−180, 180)
  for (int i = 0; i < 10000; ++i) {
    truth += step(rng);
    ASSERT_NEAR(u.unwrap(wrap360(truth)), truth, 1e-6) << i;
  }
  EXPECT_GT(std::abs(truth), 360.0);  // the walk left the first turn (seeded)
}

TEST(EncoderUnwrap, PlacesALimitedAxisByItsTravelAfterTheLinkWasLost) {
  // Travel −90..90 with an encoder reading 0..360: 350 is −10, 80 is 80.
  EncoderUnwrap u(360.0, -90.0, 90.0, false);
  EXPECT_NEAR(u.unwrap(350.0), -10.0, 1e-12);
  EXPECT_NEAR(u.unwrap(10.0), 10.0, 1e-12);
  u.forget();
  EXPECT_NEAR(u.unwrap(275.0), -85.0, 1e-12);
  EXPECT_NEAR(u.wrap(-85.0), 275.0, 1e-12);
  EXPECT_NEAR(u.wrap(720.0), 0.0, 1e-12);
  EXPECT_GE(u.wrap(-1e-17), 0.0);
  EXPECT_LT(u.wrap(-1e-17), 360.0);
}

// Reads of a 500 Hz IMU every ~10 ms (seeded jitter), with a burst at the start: 3 s of old
// samples delivered in 40 ms, as a USB adapter's buffer would after the open.
struct Arrivals {
  std::vector<std::pair<int64_t, int>> reads;  // (t_ns, samples)
};

Arrivals burst_then_steady(double rate_hz, double steady_s, double backlog_s, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> jitter(-3e-3, 3e-3);
  Arrivals a;
  const int64_t t0 = 1'000'000'000;
  const int backlog = static_cast<int>(backlog_s * rate_hz);
  for (int k = 0; k < 8; ++k) a.reads.push_back({t0 + k * 5'000'000, backlog / 8});
  // Then the live stream: sample i exists at t0 + 40 ms + i / rate; a read every 10 ms
  // (± 3 ms) takes every sample that exists by then.
  const double start_s = 0.04;
  long delivered = 0;
  for (int j = 1; j * 0.01 < steady_s; ++j) {
    const double read_s = start_s + j * 0.01 + jitter(rng);
    const long exist = static_cast<long>(std::floor((read_s - start_s) * rate_hz)) + 1;
    if (exist > delivered) {
      a.reads.push_back(
          {t0 + static_cast<int64_t>(read_s * 1e9), static_cast<int>(exist - delivered)});
      delivered = exist;
    }
  }
  return a;
}

TEST(RateMeter, IgnoresABacklogBurstAndReadsZeroWhenSilent) {
  const Arrivals a = burst_then_steady(500.0, 4.0, 3.0, 11);
  RateMeter m;
  uint64_t total = 0;
  for (const auto& [t, n] : a.reads) {
    for (int i = 0; i < n; ++i) m.on_sample(t);
    total += static_cast<uint64_t>(n);
  }
  const int64_t t_end = a.reads.back().first;
  const double span_s = static_cast<double>(t_end - a.reads.front().first) * 1e-9;
  // What a plain count over the listening time says: far off (the burst counted as new).
  EXPECT_GT(static_cast<double>(total) / span_s, 1.3 * 500.0);
  // The meter: within 2 % (10 ms reads of ~5 samples, ±1.5 ms jitter: < 1 % per segment).
  EXPECT_NEAR(m.rate_hz(t_end), 500.0, 10.0);
  // Even with the burst inside its window (0.5 s after it).
  RateMeter early;
  for (const auto& [t, n] : a.reads) {
    if (t > a.reads.front().first + 900'000'000) break;
    for (int i = 0; i < n; ++i) early.on_sample(t);
  }
  EXPECT_NEAR(early.rate_hz(a.reads.front().first + 900'000'000), 500.0, 15.0);
  // Nothing for more than a second: 0.
  EXPECT_EQ(m.rate_hz(t_end + 1'100'000'000), 0.0);
}

TEST(RateMeter, OneSampleAReadAtAnEvenRate) {
  RateMeter m;
  for (int k = 0; k < 3000; ++k) m.on_sample(1'000'000'000 + int64_t{k} * 1'000'000);
  EXPECT_NEAR(m.rate_hz(), 1000.0, 1.0);
}

// Bytes written into the line before the driver opens it are dropped (tcflush and a first
// read discarded); the first sample delivered is one written after the open.
TEST(OpenSerialFd, DropsWhatWaitedInTheLineBeforeTheOpen) {
  testing::OpenPty pty;
  ASSERT_TRUE(pty.ok());
  pty.write_all(std::string(3000, 'x'));  // stale bytes in the kernel's buffer
  auto fd = open_serial_fd(pty.slave_path(), 115200);
  ASSERT_TRUE(fd.ok()) << fd.error().message;
  char buf[64];
  EXPECT_LT(::read(*fd, buf, sizeof buf), 0);  // nothing left to read
  EXPECT_EQ(errno, EAGAIN);
  pty.write_all("fresh");
  std::string got;
  for (int i = 0; i < 200 && got.size() < 5; ++i) {
    const ssize_t n = ::read(*fd, buf, sizeof buf);
    if (n > 0)
      got.append(buf, static_cast<size_t>(n));
    else
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  EXPECT_EQ(got, "fresh");
  ::close(*fd);
}

}  // namespace
}  // namespace calstand::drivers
