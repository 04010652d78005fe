// The IMU stream as bytes: SLCAN lines that protocol/'s parser reads back into the sample's
// values (per the config's signal map), the counter, the sample frame last, determinism, and
// the CAN faults at the byte level.

#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "config/load_config.hpp"
#include "protocol/can_signal.hpp"
#include "protocol/serial_frame.hpp"
#include "protocol/slcan.hpp"
#include "sim_stand/imu_model.hpp"
#include "sim_stand/imu_stream.hpp"
#include "tests/sim/sim_toml.hpp"

namespace calstand::sim {
namespace {

using testing::kSimToml;

ImuSample make_sample(uint64_t index) {
  ImuSample s;
  s.index = index;
  s.acc_mps2 = {0.123456, -9.80665 + 0.000001 * static_cast<double>(index % 7), 1.5};
  s.gyro_radps = {7.29e-5, -0.0123, 1.0471975};
  s.temperature_c = 24.5;
  return s;
}

std::vector<protocol::CanFrame> parse_all(const std::string& text, uint64_t* bad = nullptr) {
  protocol::SlcanParser p;
  p.feed(text);
  std::vector<protocol::CanFrame> frames;
  for (protocol::SlcanItem it = p.next(); it.kind != protocol::SlcanKind::need_more;
       it = p.next()) {
    if (it.kind == protocol::SlcanKind::frame) frames.push_back(it.frame);
  }
  if (bad) *bad = p.counters().bad_lines;
  return frames;
}

double value_of(const ImuSample& s, protocol::Quantity q) {
  using protocol::Quantity;
  switch (q) {
    case Quantity::acc_x:
      return s.acc_mps2.x();
    case Quantity::acc_y:
      return s.acc_mps2.y();
    case Quantity::acc_z:
      return s.acc_mps2.z();
    case Quantity::gyro_x:
      return s.gyro_radps.x();
    case Quantity::gyro_y:
      return s.gyro_radps.y();
    case Quantity::gyro_z:
      return s.gyro_radps.z();
    case Quantity::temperature:
      return s.temperature_c;
    case Quantity::counter:
      return static_cast<double>(s.index);
  }
  return 0;
}

TEST(ImuStream, SlcanDecodesBackToTheSampleThroughTheSignalMap) {
  const config::StandConfig stand = config::load_stand_config(kSimToml);
  const SimConfig sim = load_sim_config(kSimToml);
  ImuStream stream(stand.imu, sim);
  const ImuSample s = make_sample(70001);  // past 2^16: the 16-bit counter wraps
  std::string text;
  stream.append_slcan(s, text);
  const auto frames = parse_all(text);
  ASSERT_FALSE(frames.empty());
  EXPECT_EQ(frames.back().id, stand.imu.sample_frame);  // completes the sample: last
  int checked = 0;
  for (const protocol::CanSignalSpec& sig : stand.imu.signals) {
    const protocol::CanFrame* f = nullptr;
    for (const auto& fr : frames) {
      if (fr.id == sig.frame_id) f = &fr;
    }
    ASSERT_NE(f, nullptr);
    const double got = protocol::extract_signal(*f, sig);
    if (sig.quantity == protocol::Quantity::counter) {
      EXPECT_EQ(got, 70001 % 65536);
    } else {
      // Rounded to the signal's resolution: half an LSB.
      EXPECT_NEAR(got, value_of(s, sig.quantity), sig.scale / 2 + 1e-12)
          << protocol::to_string(sig.quantity);
    }
    ++checked;
  }
  EXPECT_EQ(checked, static_cast<int>(stand.imu.signals.size()));
}

TEST(ImuStream, TimestampsAreTheSampleTimeInMilliseconds) {
  const config::StandConfig stand = config::load_stand_config(kSimToml);
  SimConfig sim = load_sim_config(kSimToml);
  sim.slcan_timestamps = true;
  sim.imu_rate_hz = 500;
  ImuStream stream(stand.imu, sim);
  std::string text;
  stream.append_slcan(make_sample(30500), text);  // t = 61 s → 1000 ms after the wrap
  protocol::SlcanParser p;
  p.feed(text);
  const protocol::SlcanItem it = p.next();
  ASSERT_EQ(it.kind, protocol::SlcanKind::frame);
  ASSERT_TRUE(it.timestamp_ms.has_value());
  EXPECT_EQ(*it.timestamp_ms, 1000);
}

TEST(ImuStream, SameSeedSameBytes) {
  const config::StandConfig stand = config::load_stand_config(kSimToml);
  SimConfig sim = load_sim_config(kSimToml);
  sim.faults.can_loss_percent = 3;
  sim.faults.can_corrupt_percent = 3;
  auto bytes = [&](uint64_t seed) {
    SimConfig c = sim;
    c.seed = seed;
    ImuModel imu(c, 9.81, Eigen::Vector3d(0, 4.6e-5, 5.6e-5));
    ImuStream stream(stand.imu, c);
    std::string out;
    for (int i = 0; i < 2000; ++i) {
      stream.append_slcan(imu.next(Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero()), out);
    }
    return out;
  };
  const std::string a = bytes(5), b = bytes(5), c = bytes(6);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
}

TEST(ImuStream, FrameLossAtTheConfiguredRate) {
  const config::StandConfig stand = config::load_stand_config(kSimToml);
  SimConfig sim = load_sim_config(kSimToml);
  sim.faults.can_loss_percent = 20;
  ImuStream stream(stand.imu, sim);
  std::string text;
  const int samples = 5000;
  for (int i = 0; i < samples; ++i) stream.append_slcan(make_sample(i), text);
  const size_t per_sample = stream.can_frames(make_sample(0)).size();
  const double total = static_cast<double>(samples * per_sample);
  const auto frames = parse_all(text);
  EXPECT_EQ(frames.size() + stream.counters().lost, total);
  // Binomial: σ of the lost fraction √(p(1−p)/n) = 0.28 % at n = 20000; 4σ = 1.1 %.
  EXPECT_NEAR(stream.counters().lost / total, 0.20, 0.011);
}

TEST(ImuStream, EveryCorruptedLineIsRejectedByTheParser) {
  const config::StandConfig stand = config::load_stand_config(kSimToml);
  SimConfig sim = load_sim_config(kSimToml);
  sim.faults.can_corrupt_percent = 10;
  ImuStream stream(stand.imu, sim);
  std::string text;
  for (int i = 0; i < 3000; ++i) stream.append_slcan(make_sample(i), text);
  uint64_t bad = 0;
  const auto frames = parse_all(text, &bad);
  EXPECT_GT(stream.counters().corrupted, 0u);
  EXPECT_EQ(bad, stream.counters().corrupted);
  EXPECT_EQ(frames.size(), stream.counters().frames);
  // 12000 frames at 10 %: 4σ = 1.1 %.
  EXPECT_NEAR(stream.counters().corrupted / 12000.0, 0.10, 0.011);
}

TEST(ImuStream, SerialFramesDecodeAndCorruptionFailsTheChecksum) {
  config::StandConfig stand = config::load_stand_config(kSimToml);
  stand.imu.transport = config::ImuTransport::serial;
  protocol::SerialFrameSpec spec;
  spec.sync = {0xAA, 0x55};
  spec.checksum = protocol::Checksum::crc16_ccitt_false;
  using protocol::FieldType;
  using protocol::Quantity;
  spec.fields = {{Quantity::acc_x, 2, FieldType::int32, 1e-6},
                 {Quantity::acc_y, 6, FieldType::int32, 1e-6},
                 {Quantity::gyro_z, 10, FieldType::float32, 1.0},
                 {Quantity::counter, 14, FieldType::uint8, 1.0}};
  spec.length = 17;
  stand.imu.serial_frame = spec;
  SimConfig sim = load_sim_config(kSimToml);
  sim.faults.can_corrupt_percent = 25;
  ImuStream stream(stand.imu, sim);
  std::string out;
  for (int i = 0; i < 400; ++i) stream.append_serial(make_sample(static_cast<uint64_t>(i)), out);
  protocol::SerialFrameParser parser(spec);
  parser.feed(std::span(reinterpret_cast<const uint8_t*>(out.data()), out.size()));
  uint64_t good = 0;
  for (auto it = parser.next(); it.kind != protocol::SerialKind::need_more; it = parser.next()) {
    if (it.kind != protocol::SerialKind::frame) continue;
    const uint64_t counter = static_cast<uint64_t>(it.values[static_cast<int>(Quantity::counter)]);
    const ImuSample s = make_sample(counter);  // uint8 counter: the low byte of the index
    EXPECT_NEAR(it.values[static_cast<int>(Quantity::acc_x)], s.acc_mps2.x(), 0.5e-6);
    EXPECT_FLOAT_EQ(static_cast<float>(it.values[static_cast<int>(Quantity::gyro_z)]),
                    static_cast<float>(s.gyro_radps.z()));
    ++good;
  }
  EXPECT_EQ(good, stream.counters().frames);
  EXPECT_EQ(parser.counters().checksum_errors, stream.counters().corrupted);
  EXPECT_GT(stream.counters().corrupted, 0u);
}

}  // namespace
}  // namespace calstand::sim
