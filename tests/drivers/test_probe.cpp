// standd --probe's document (docs/api.md) against peers that are not ours: a pymodbus TCP server
// whose register map was written from docs/configuration.md alone, and python-can's slcan interface
// writing IMU frames into a pty. The config is TOML, parsed by the project's config loader.
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>

#include <boost/asio/io_context.hpp>
#include <cmath>
#include <thread>

#include "config/load_config.hpp"
#include "drivers/make_drivers.hpp"
#include "drivers/modbus_table.hpp"
#include "drivers/probe.hpp"
#include "pty_helpers.hpp"

namespace calstand::drivers {
namespace {

int free_tcp_port() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a);
  socklen_t len = sizeof a;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
  ::close(fd);
  return ntohs(a.sin_port);
}

std::string stand_toml(int port, const std::string& imu_device) {
  return R"(
[site]
latitude_deg = 48.1

[table]
transport = "modbus-tcp"
host = "127.0.0.1"
port = )" +
         std::to_string(port) + R"(
unit_id = 5
timeout_ms = 1000
retries = 1

[[table.axis]]
name = "outer"
axis = [0, 0, 1]
target  = {register = 1000, kind = "holding", type = "int32", word_order = "little", scale = 1e-4}
encoder = {register = 2000, kind = "input", type = "int32", word_order = "little", scale = 1e-4}
command = {register = 1010, kind = "holding", type = "uint16", move = 17, rate = 18, stop = 19}
status  = {register = 1020, kind = "holding", type = "uint16", in_position_bit = 3, fault_bit = 9, interlock_ok_bit = 12}

[[table.axis]]
name = "inner"
axis = [1, 0, 0]
target  = {register = 3000, kind = "holding", type = "float32", word_order = "big", scale = 1.0}
encoder = {register = 3100, kind = "holding", type = "float32", word_order = "big", scale = 1.0}
command = {register = 3200, kind = "holding", type = "uint16", move = 1, rate = 2, stop = 0}
status  = {register = 3300, kind = "input", type = "uint16", in_position_bit = 0, fault_bit = 1}

[imu]
transport = "slcan"
device = ")" +
         imu_device + R"("
baud = 115200
can_bitrate = 500000
sample_frame = 0x18FF0101

[[imu.signal]]
quantity = "acc_x"
frame = 0x100
start_bit = 0
length = 16
byte_order = "little"
signed = true
scale = 0.001
[[imu.signal]]
quantity = "acc_y"
frame = 0x100
start_bit = 16
length = 16
byte_order = "little"
signed = true
scale = 0.001
[[imu.signal]]
quantity = "acc_z"
frame = 0x100
start_bit = 32
length = 16
byte_order = "little"
signed = true
scale = 0.001
[[imu.signal]]
quantity = "gyro_x"
frame = 0x18FF0101
extended = true
start_bit = 7
length = 16
byte_order = "big"
signed = true
scale = 1e-4
[[imu.signal]]
quantity = "gyro_y"
frame = 0x18FF0101
extended = true
start_bit = 23
length = 16
byte_order = "big"
signed = true
scale = 1e-4
[[imu.signal]]
quantity = "gyro_z"
frame = 0x18FF0101
extended = true
start_bit = 39
length = 16
byte_order = "big"
signed = true
scale = 1e-4
[[imu.signal]]
quantity = "counter"
frame = 0x18FF0101
extended = true
start_bit = 55
length = 8
byte_order = "big"
signed = false
scale = 1
)";
}

TEST(Probe, ReportsAnglesBitsAndASampleFromForeignPeers) {
  const int port = free_tcp_port();
  testing::ChildProcess table({"/usr/bin/python3",
                               CALSTAND_SOURCE_DIR "/tests/drivers/pymodbus_table.py",
                               std::to_string(port)});
  testing::SocatPair pair("probe");
  ASSERT_TRUE(pair.ready());
  testing::ChildProcess imu({"/usr/bin/python3",
                             CALSTAND_SOURCE_DIR "/tests/drivers/slcan_writer.py", pair.a(), "200",
                             "0.005", "loop"});

  const config::StandConfig cfg =
      config::parse_stand_config(stand_toml(port, pair.b()), "probe.toml");
  {
    // Wait for pymodbus to listen (Python start-up on a loaded machine).
    ModbusTable t(cfg.table);
    for (int i = 0; i < 300 && !t.connect().ok(); ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    ASSERT_TRUE(t.connected()) << "pymodbus server did not come up";
  }
  {
    // And for python-can to be writing, so that the probe's one-second window sees samples.
    boost::asio::io_context io;
    auto imu = make_imu_source(cfg.imu);
    bool got = false;
    ASSERT_TRUE(imu->start(
                       io, [&](const ImuSample&) { got = true; }, [](const Error&) {})
                    .ok());
    for (int i = 0; i < 300 && !got; ++i) io.run_for(std::chrono::milliseconds(100));
    imu->stop();
    ASSERT_TRUE(got) << "the python-can writer did not start";
  }

  auto doc = probe_stand(cfg, 1.0);
  ASSERT_TRUE(doc.ok()) << doc.error().message;
  const nlohmann::json& j = *doc;
  SCOPED_TRACE(j.dump(2));

  const auto& outer = j.at("table").at("axes").at("outer");
  EXPECT_NEAR(outer.at("encoder_deg").get<double>(), 123.4567, 1e-9);  // 1234567 counts · 1e-4
  EXPECT_TRUE(outer.at("in_position").get<bool>());
  EXPECT_FALSE(outer.at("fault").get<bool>());
  EXPECT_TRUE(outer.at("interlock_ok").get<bool>());
  const auto& inner = j.at("table").at("axes").at("inner");
  EXPECT_EQ(inner.at("encoder_deg").get<double>(), -45.25);  // exact in float32
  EXPECT_FALSE(inner.at("in_position").get<bool>());
  EXPECT_TRUE(inner.at("fault").get<bool>());

  const auto& imu_doc = j.at("imu");
  EXPECT_GT(imu_doc.at("frames").get<uint64_t>(), 0u);
  EXPECT_GT(imu_doc.at("rate_hz").get<double>(), 0.0);
  const auto acc = imu_doc.at("sample").at("acc").get<std::vector<double>>();
  const auto gyro = imu_doc.at("sample").at("gyro").get<std::vector<double>>();
  ASSERT_EQ(acc.size(), 3u);
  ASSERT_EQ(gyro.size(), 3u);
  // Whichever sample k came last, the writer's layout fixes these relations:
  // acc = (1000+k, −2000−k, 9810) mm/s², gyro = (k−50, 7, −3) · 1e-4 rad/s, counter = k.
  const double k = std::round(acc[0] / 0.001) - 1000.0;
  EXPECT_GE(k, 0.0);
  EXPECT_LT(k, 200.0);
  EXPECT_NEAR(acc[1], -(2000.0 + k) * 0.001, 1e-12);
  EXPECT_NEAR(acc[2], 9.81, 1e-12);
  EXPECT_NEAR(gyro[0], (k - 50.0) * 1e-4, 1e-15);
  EXPECT_NEAR(gyro[1], 7e-4, 1e-15);
  EXPECT_NEAR(gyro[2], -3e-4, 1e-15);
  EXPECT_EQ(imu_doc.at("sample").at("counter").get<double>(), k);
}

TEST(Probe, FailsWithTheReasonWhenTheTableIsAbsent) {
  const config::StandConfig cfg =
      config::parse_stand_config(stand_toml(free_tcp_port(), "/dev/null"), "probe.toml");
  auto doc = probe_stand(cfg, 0.2);
  ASSERT_FALSE(doc.ok());
  EXPECT_NE(doc.error().message.find("table"), std::string::npos) << doc.error().message;
  EXPECT_NE(doc.error().message.find("connect"), std::string::npos) << doc.error().message;
}

}  // namespace
}  // namespace calstand::drivers
