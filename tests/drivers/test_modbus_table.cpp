// ModbusTable against a real libmodbus server (TCP loopback and RTU over a socat pty pair),
// with a register map unlike the defaults: int32 counts low word first, rate in mdps, status
// in a holding register with an interlock bit, unusual command values, a float32 axis.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <thread>

#include "drivers/modbus_table.hpp"
#include "modbus_test_server.hpp"
#include "pty_helpers.hpp"

namespace calstand::drivers {
namespace {

using protocol::RegisterKind;
using protocol::RegisterSpec;
using protocol::RegisterType;
using protocol::WordOrder;

constexpr double kDegPerCount = 360.0 / 1048576.0;  // a 20-bit encoder

RegisterSpec reg(uint16_t address, RegisterKind kind, RegisterType type, WordOrder order,
                 double scale) {
  RegisterSpec r;
  r.address = address;
  r.kind = kind;
  r.type = type;
  r.word_order = order;
  r.scale = scale;
  return r;
}

// Register map (written for this test, not the project's defaults):
//  outer: target  H100 int32 low-word-first counts; encoder I200 int32 LWF counts;
//         rate H110 int32 LWF mdps; command H120 move=3 rate=5 stop=9;
//         status H130 in_position bit 4, fault bit 7, interlock_ok bit 2.
//  inner: target H300 float32 big deg; encoder I310 float32 big; command H320 (1/2/0);
//         status I330 bits 0/1, no interlock.
//  heartbeat H400 every 100 ms.
config::TableConfig table_config() {
  config::TableConfig c;
  c.transport = config::TableTransport::modbus_tcp;
  c.host = "127.0.0.1";
  c.timeout_ms = 200;
  c.retries = 2;
  config::TableAxis outer;
  outer.name = "outer";
  outer.target =
      reg(100, RegisterKind::holding, RegisterType::int32, WordOrder::little, kDegPerCount);
  outer.encoder =
      reg(200, RegisterKind::input, RegisterType::int32, WordOrder::little, kDegPerCount);
  outer.rate = reg(110, RegisterKind::holding, RegisterType::int32, WordOrder::little, 0.001);
  outer.command.reg = reg(120, RegisterKind::holding, RegisterType::uint16, WordOrder::big, 1.0);
  outer.command.move = 3;
  outer.command.rate = 5;
  outer.command.stop = 9;
  outer.status.reg = reg(130, RegisterKind::holding, RegisterType::uint16, WordOrder::big, 1.0);
  outer.status.in_position_bit = 4;
  outer.status.fault_bit = 7;
  outer.status.interlock_ok_bit = 2;
  config::TableAxis inner;
  inner.name = "inner";
  inner.target = reg(300, RegisterKind::holding, RegisterType::float32, WordOrder::big, 1.0);
  inner.encoder = reg(310, RegisterKind::input, RegisterType::float32, WordOrder::big, 1.0);
  inner.command.reg = reg(320, RegisterKind::holding, RegisterType::uint16, WordOrder::big, 1.0);
  inner.status.reg = reg(330, RegisterKind::input, RegisterType::uint16, WordOrder::big, 1.0);
  c.axes = {outer, inner};
  config::Heartbeat hb;
  hb.reg = reg(400, RegisterKind::holding, RegisterType::uint16, WordOrder::big, 1.0);
  hb.period_ms = 100;
  c.heartbeat = hb;
  return c;
}

// The drive: a move copies the target to the encoder and sets in_position; a rate command
// sets in_position (at speed); stop clears the command. Interlock closed at start.
void drive(modbus_mapping_t* m) {
  auto& H = m->tab_registers;
  auto& I = m->tab_input_registers;
  if (H[120] == 3) {
    I[200] = H[100];
    I[201] = H[101];
    H[130] |= (1u << 4);
    H[120] = 0;
  } else if (H[120] == 5) {
    H[130] |= (1u << 4);
    H[120] = 0;
  }
  if (H[320] == 1) {
    I[310] = H[300];
    I[311] = H[301];
    I[330] |= 1u;
    H[320] = 0;
  }
}

std::unique_ptr<testing::ModbusTestServer> start_tcp_server() {
  auto s = testing::ModbusTestServer::tcp(drive);
  s->with_map([](modbus_mapping_t* m) { m->tab_registers[130] = 1u << 2; });
  return s;
}

TEST(ModbusTable, MovesReadsAndWritesTheRegisterMapOverTcp) {
  auto server = start_tcp_server();
  auto cfg = table_config();
  cfg.port = server->port();
  ModbusTable table(cfg);
  ASSERT_TRUE(table.connect().ok());
  EXPECT_TRUE(table.connected());

  ASSERT_TRUE(table.move_to(0, 45.0).ok());
  // 45° = 131072 counts = 0x00020000, low word first.
  server->with_map([](modbus_mapping_t* m) {
    EXPECT_EQ(m->tab_registers[100], 0x0000);
    EXPECT_EQ(m->tab_registers[101], 0x0002);
  });
  ASSERT_TRUE(table.move_to(1, -12.5).ok());
  // −12.5f = 0xC1480000, high word first.
  server->with_map([](modbus_mapping_t* m) {
    EXPECT_EQ(m->tab_registers[300], 0xC148);
    EXPECT_EQ(m->tab_registers[301], 0x0000);
  });
  auto state = table.read_state();
  ASSERT_TRUE(state.ok()) << state.error().message;
  ASSERT_EQ(state->axes.size(), 2u);
  EXPECT_NEAR(state->axes[0].encoder_deg, 45.0, kDegPerCount / 2);  // one count resolution
  EXPECT_TRUE(state->axes[0].in_position);
  EXPECT_FALSE(state->axes[0].fault);
  EXPECT_TRUE(state->axes[0].interlock_ok);
  EXPECT_EQ(state->axes[0].status_raw, (1u << 4) | (1u << 2));
  EXPECT_DOUBLE_EQ(state->axes[1].encoder_deg, -12.5);
  EXPECT_TRUE(state->axes[1].in_position);

  // A negative angle in counts: −90° = −262144 = 0xFFFC0000.
  ASSERT_TRUE(table.move_to(0, -90.0).ok());
  server->with_map([](modbus_mapping_t* m) {
    EXPECT_EQ(m->tab_registers[100], 0x0000);
    EXPECT_EQ(m->tab_registers[101], 0xFFFC);
  });

  ASSERT_TRUE(table.start_rate(0, 30.0).ok());
  server->with_map([](modbus_mapping_t* m) {
    EXPECT_EQ(m->tab_registers[110], 30000);  // mdps, low word first
    EXPECT_EQ(m->tab_registers[111], 0);
  });
  EXPECT_FALSE(table.start_rate(1, 10.0).ok());  // inner has no rate register

  ASSERT_TRUE(table.stop_all().ok());
  server->with_map([](modbus_mapping_t* m) {
    EXPECT_EQ(m->tab_registers[120], 9);
    EXPECT_EQ(m->tab_registers[320], 0);
  });

  // Fault bit.
  server->with_map([](modbus_mapping_t* m) { m->tab_registers[130] |= 1u << 7; });
  state = table.read_state();
  ASSERT_TRUE(state.ok());
  EXPECT_TRUE(state->axes[0].fault);
  EXPECT_EQ(table.error_count(), 0u);
}

TEST(ModbusTable, RefusesMotionWhileTheInterlockIsOpen) {
  auto server = start_tcp_server();
  server->with_map([](modbus_mapping_t* m) { m->tab_registers[130] = 0; });
  auto cfg = table_config();
  cfg.port = server->port();
  ModbusTable table(cfg);
  ASSERT_TRUE(table.connect().ok());
  auto r = table.move_to(0, 10.0);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("interlock"), std::string::npos);
  server->with_map([](modbus_mapping_t* m) {
    EXPECT_EQ(m->tab_registers[100], 0);  // the target was never written
    EXPECT_EQ(m->tab_registers[101], 0);
  });
  EXPECT_FALSE(table.start_rate(0, 10.0).ok());
  EXPECT_TRUE(table.move_to(1, 10.0).ok());  // inner has no interlock bit
}

TEST(ModbusTable, HeartbeatCountsAtItsPeriod) {
  auto server = start_tcp_server();
  auto cfg = table_config();
  cfg.port = server->port();
  ModbusTable table(cfg);
  ASSERT_TRUE(table.connect().ok());
  auto hb = [&] {
    uint16_t v = 0;
    server->with_map([&](modbus_mapping_t* m) { v = m->tab_registers[400]; });
    return v;
  };
  // connect() has read the table, and its first transaction wrote the first heartbeat.
  const uint16_t first = hb();
  EXPECT_EQ(first, 1);
  const int64_t t = table.last_heartbeat_ok_ns();
  ASSERT_GT(t, 0);
  ASSERT_TRUE(table.service_heartbeat(t + 50'000'000).ok());  // 50 ms later: not due
  EXPECT_EQ(hb(), 1);
  ASSERT_TRUE(table.service_heartbeat(t + 100'000'000).ok());
  EXPECT_EQ(hb(), 2);
  EXPECT_EQ(table.last_heartbeat_ok_ns(), t + 100'000'000);
}

// The drive's watchdog must not wait for a command's retries: a due heartbeat is written
// between two attempts of a transaction that times out (the order of the requests the
// server saw, not their timing).
TEST(ModbusTable, HeartbeatGoesBetweenTheAttemptsOfARetriedCommand) {
  auto server = start_tcp_server();
  auto cfg = table_config();
  cfg.port = server->port();
  cfg.timeout_ms = 150;  // longer than the heartbeat's 100 ms period
  ModbusTable table(cfg);
  ASSERT_TRUE(table.connect().ok());
  const size_t before = server->request_log().size();
  server->silent_address = 200;
  server->silent_requests = 2;  // the first read and its first retry get no answer
  ASSERT_TRUE(table.read_value(table_config().axes[0].encoder).ok());
  const auto log = server->request_log();
  std::vector<std::pair<int, int>> seen(log.begin() + static_cast<long>(before), log.end());
  // read (lost) · heartbeat · read (lost) · heartbeat · read (answered)
  const std::pair<int, int> read{0x04, 200}, beat{0x06, 400};
  ASSERT_EQ(seen.size(), 5u);
  EXPECT_EQ(seen[0], read);
  EXPECT_EQ(seen[1], beat);
  EXPECT_EQ(seen[2], read);
  EXPECT_EQ(seen[3], beat);
  EXPECT_EQ(seen[4], read);
}

// A single-turn encoder (modulo_deg 360) reads 0 ≤ angle < 360; the driver hands out a
// continuous angle, and writes the axis's target within one turn.
TEST(ModbusTable, UnwrapsAModuloEncoderAndWrapsItsTarget) {
  auto server = start_tcp_server();
  auto cfg = table_config();
  cfg.port = server->port();
  cfg.axes[1].encoder_modulo_deg = 360.0;
  cfg.axes[1].continuous = true;
  ModbusTable table(cfg);
  ASSERT_TRUE(table.connect().ok());
  auto set_encoder = [&](float deg) {  // float32, high word first
    uint32_t bits = 0;
    std::memcpy(&bits, &deg, sizeof bits);
    server->with_map([&](modbus_mapping_t* m) {
      m->tab_input_registers[310] = static_cast<uint16_t>(bits >> 16);
      m->tab_input_registers[311] = static_cast<uint16_t>(bits & 0xFFFF);
    });
  };
  // A turn and a half forward in steps of 90° (well below half a turn per read), then back.
  std::vector<double> got;
  for (float reading : {350.0f, 80.0f, 170.0f, 260.0f, 350.0f, 80.0f, 350.0f, 260.0f}) {
    set_encoder(reading);
    auto a = table.read_axis(1);
    ASSERT_TRUE(a.ok()) << a.error().message;
    got.push_back(a->encoder_deg);
  }
  // The first reading is placed in [−180°, 180°) on a continuous axis.
  const std::vector<double> want = {-10, 80, 170, 260, 350, 440, 350, 260};
  ASSERT_EQ(got.size(), want.size());
  for (size_t i = 0; i < want.size(); ++i) EXPECT_NEAR(got[i], want[i], 1e-4) << i;
  ASSERT_TRUE(table.move_to(1, 440.0 + 360.0).ok());
  float target = 0;
  server->with_map([&](modbus_mapping_t* m) {
    const uint32_t bits = (uint32_t{m->tab_registers[300]} << 16) | m->tab_registers[301];
    std::memcpy(&target, &bits, sizeof target);
  });
  EXPECT_NEAR(target, 80.0, 1e-4);
}

TEST(ModbusTable, ExceptionIsReportedAndNotRetried) {
  auto server = start_tcp_server();
  auto cfg = table_config();
  cfg.port = server->port();
  ModbusTable table(cfg);
  ASSERT_TRUE(table.connect().ok());
  server->exception_address = 201;  // the outer encoder's second word
  const int before = server->requests;
  auto s = table.read_state();
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("exception"), std::string::npos) << s.error().message;
  EXPECT_NE(s.error().message.find("outer encoder"), std::string::npos) << s.error().message;
  EXPECT_EQ(server->requests - before, 1);  // retrying would not change the drive's mind
  EXPECT_TRUE(table.connected());           // an exception is an answer: the link is fine
}

TEST(ModbusTable, RetriesThroughATimeoutAndFailsAfterTheLastRetry) {
  auto server = start_tcp_server();
  auto cfg = table_config();
  cfg.port = server->port();
  cfg.heartbeat.reset();  // only the reads count here
  ModbusTable table(cfg);
  ASSERT_TRUE(table.connect().ok());
  server->silent_requests = 1;  // one lost answer: the retry gets through
  auto s = table.read_state();
  ASSERT_TRUE(s.ok()) << s.error().message;
  EXPECT_EQ(table.error_count(), 1u);

  server->silent_requests = 1000;  // the drive stops answering
  const int before = server->requests;
  s = table.read_state();
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("3 attempts"), std::string::npos) << s.error().message;
  EXPECT_EQ(server->requests - before, 3);  // retries = 2 → three tries, then give up
  server->silent_requests = 0;
  s = table.read_state();
  EXPECT_TRUE(s.ok());
}

TEST(ModbusTable, ReconnectsAfterADroppedConnection) {
  auto server = start_tcp_server();
  auto cfg = table_config();
  cfg.port = server->port();
  ModbusTable table(cfg);
  ASSERT_TRUE(table.connect().ok());
  const int conns = server->connections;
  server->drop_after_next = true;
  for (int i = 0; i < 5; ++i) {
    auto s = table.read_state();
    ASSERT_TRUE(s.ok()) << i << ": " << s.error().message;
  }
  EXPECT_EQ(server->connections, conns + 1);
}

TEST(ModbusTable, BacksOffWhenTheTableIsUnreachable) {
  uint16_t free_port = 0;
  {
    auto s = testing::ModbusTestServer::tcp(nullptr);
    free_port = static_cast<uint16_t>(s->port());
  }  // closed: nothing listens there now
  auto cfg = table_config();
  cfg.port = free_port;
  ModbusTable table(cfg);
  auto first = table.connect();
  ASSERT_FALSE(first.ok());
  EXPECT_NE(first.error().message.find("connect"), std::string::npos) << first.error().message;
  auto second = table.connect();  // within 200 ms: refused without a new attempt
  ASSERT_FALSE(second.ok());
  EXPECT_NE(second.error().message.find("next connect attempt"), std::string::npos)
      << second.error().message;
  EXPECT_FALSE(table.read_state().ok());
}

TEST(ModbusTable, ReadsAndWritesCoilsDiscreteInputsAndRawValues) {
  auto server = start_tcp_server();
  server->with_map([](modbus_mapping_t* m) {
    m->tab_input_bits[5] = 1;
    m->tab_input_registers[50] = 0x8000;  // int16 −32768
  });
  auto cfg = table_config();
  cfg.port = server->port();
  ModbusTable table(cfg);
  ASSERT_TRUE(table.connect().ok());
  const RegisterSpec coil = reg(3, RegisterKind::coil, RegisterType::uint16, WordOrder::big, 1.0);
  const RegisterSpec di =
      reg(5, RegisterKind::discrete_input, RegisterType::uint16, WordOrder::big, 1.0);
  ASSERT_TRUE(table.write_value(coil, 1.0).ok());
  server->with_map([](modbus_mapping_t* m) { EXPECT_EQ(m->tab_bits[3], 1); });
  auto c = table.read_value(coil);
  ASSERT_TRUE(c.ok());
  EXPECT_EQ(*c, 1.0);
  auto d = table.read_value(di);
  ASSERT_TRUE(d.ok());
  EXPECT_EQ(*d, 1.0);
  EXPECT_FALSE(table.write_value(di, 1.0).ok());  // read-only
  auto v = table.read_value(reg(50, RegisterKind::input, RegisterType::int16, WordOrder::big, 0.5));
  ASSERT_TRUE(v.ok());
  EXPECT_EQ(*v, -16384.0);
  // A target the register cannot hold is refused before anything is written.
  const int before = server->requests;
  auto big = table.move_to(1, 1e40);  // beyond float32
  EXPECT_FALSE(big.ok());
  auto wrap = table.move_to(0, 1e6);  // 1e6° in 20-bit counts overflows int32
  ASSERT_FALSE(wrap.ok());
  EXPECT_NE(wrap.error().message.find("int32"), std::string::npos) << wrap.error().message;
  EXPECT_EQ(server->requests - before, 0);  // refused before any request went out
}

TEST(ModbusTable, WorksOverRtuOnAPtyPair) {
  testing::SocatPair pty("rtu");
  ASSERT_TRUE(pty.ready()) << "socat did not create the pty pair";
  auto server = testing::ModbusTestServer::rtu(pty.a(), 7, drive);
  server->with_map([](modbus_mapping_t* m) { m->tab_registers[130] = 1u << 2; });
  auto cfg = table_config();
  cfg.transport = config::TableTransport::modbus_rtu;
  cfg.device = pty.b();
  cfg.baud = 115200;
  cfg.unit_id = 7;
  cfg.timeout_ms = 500;
  ModbusTable table(cfg);
  auto c = table.connect();
  ASSERT_TRUE(c.ok()) << c.error().message;
  ASSERT_TRUE(table.move_to(0, 90.0).ok());
  auto s = table.read_state();
  ASSERT_TRUE(s.ok()) << s.error().message;
  EXPECT_NEAR(s->axes[0].encoder_deg, 90.0, kDegPerCount / 2);
  EXPECT_TRUE(s->axes[0].in_position);
  EXPECT_NE(table.describe().find("modbus-rtu"), std::string::npos);
  // An exception over RTU, too.
  server->exception_address = 310;
  EXPECT_FALSE(table.read_state().ok());
}

}  // namespace
}  // namespace calstand::drivers
