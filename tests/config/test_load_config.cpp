// standd.toml parsing: the shipped example parses to the values it states, and broken files
// fail with "FILE:LINE: key: what" pointing at the offending line and key.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "common/located_error.hpp"
#include "config/load_config.hpp"
#include "tests/config/minimal_stand_toml.hpp"

using calstand::LocatedError;
using calstand::config::parse_stand_config;

namespace {

std::string example_text() {
  std::ifstream in(std::string(CALSTAND_SOURCE_DIR) + "/config/standd.example.toml");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

const char* kMinimal = calstand::config::test::kMinimalStandToml;

LocatedError error_of(const std::string& text) {
  try {
    parse_stand_config(text, "t.toml");
  } catch (const LocatedError& e) {
    return e;
  }
  ADD_FAILURE() << "no error for:\n" << text;
  return LocatedError("", 0, "", "");
}

std::string replace(std::string s, const std::string& from, const std::string& to) {
  const auto pos = s.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  return s.replace(pos, from.size(), to);
}

}  // namespace

TEST(LoadConfig, ExampleParsesToItsStatedValues) {
  const auto c = parse_stand_config(example_text(), "standd.example.toml");
  EXPECT_EQ(c.daemon.station, "stand-1");
  EXPECT_DOUBLE_EQ(c.site.latitude_deg, 50.45);
  EXPECT_FALSE(c.site.gravity_mps2.has_value());
  EXPECT_EQ(c.table.transport, calstand::config::TableTransport::modbus_tcp);
  EXPECT_EQ(c.table.port, 1502);
  ASSERT_EQ(c.table.axes.size(), 2u);
  EXPECT_EQ(c.table.axes[0].name, "outer");
  EXPECT_EQ(c.table.axes[1].name, "inner");
  // The inner axis vector is stored normalised: [sin 20°, 0, cos 20°].
  EXPECT_NEAR(c.table.axes[1].axis.norm(), 1.0, 1e-15);
  EXPECT_NEAR(c.table.axes[1].axis.x(), std::sin(20.0 * M_PI / 180), 1e-15);
  EXPECT_EQ(c.table.axes[1].target.address, 10);
  EXPECT_EQ(c.table.axes[1].target.type, calstand::protocol::RegisterType::int32);
  EXPECT_EQ(c.table.axes[0].encoder.kind, calstand::protocol::RegisterKind::input);
  EXPECT_DOUBLE_EQ(c.table.axes[0].encoder.scale, 1e-5);
  ASSERT_TRUE(c.table.axes[0].rate.has_value());
  EXPECT_EQ(c.table.axes[0].rate->address, 2);
  EXPECT_EQ(c.table.axes[0].status.interlock_ok_bit, 2);
  ASSERT_TRUE(c.table.heartbeat.has_value());
  EXPECT_EQ(c.table.heartbeat->reg.address, 100);
  EXPECT_EQ(c.table.heartbeat->period_ms, 200);
  EXPECT_EQ(c.imu.transport, calstand::config::ImuTransport::slcan);
  EXPECT_EQ(c.imu.sample_frame, 0x104u);
  ASSERT_EQ(c.imu.signals.size(), 8u);
  EXPECT_EQ(c.imu.signals[3].quantity, calstand::protocol::Quantity::gyro_x);
  EXPECT_EQ(c.imu.signals[3].start_bit, 32);
  EXPECT_DOUBLE_EQ(c.imu.signals[3].scale, 1e-7);
  EXPECT_FALSE(c.imu.signals[6].is_signed);
  ASSERT_TRUE(c.imu.noise.has_value());
  EXPECT_DOUBLE_EQ(c.imu.noise->gyro_density_radps_per_rthz, 8.7e-5);
}

TEST(LoadConfig, MinimalSerialConfigUsesDocumentedDefaults) {
  const auto c = parse_stand_config(kMinimal, "t.toml");
  EXPECT_EQ(c.daemon.api, "unix:/run/standd/api.sock");
  EXPECT_EQ(c.table.port, 502);
  EXPECT_EQ(c.table.axes[0].encoder.kind, calstand::protocol::RegisterKind::input);
  EXPECT_EQ(c.table.axes[0].target.kind, calstand::protocol::RegisterKind::holding);
  EXPECT_EQ(c.table.axes[0].command.move, 1);
  EXPECT_EQ(c.imu.device, "usb:0403:6015:A123");  // resolved by drivers/, kept verbatim
  ASSERT_TRUE(c.imu.serial_frame.has_value());
  EXPECT_EQ(c.imu.serial_frame->sync, (std::vector<uint8_t>{0xAA, 0x55}));
  EXPECT_EQ(c.imu.serial_frame->fields.size(), 6u);
  EXPECT_DOUBLE_EQ(c.imu.serial_frame->fields[5].scale, 0.001);
}

TEST(LoadConfig, SimSectionIsLeftToSimStand) {
  const std::string text = std::string(kMinimal) + "\n[sim]\nseed = 7\n[sim.imu]\nwhatever = 1\n";
  EXPECT_NO_THROW(parse_stand_config(text, "t.toml"));
}

struct BadCase {
  const char* name;
  std::string from, to;  // replace `from` in kMinimal by `to`
  int line;
  const char* key;
  const char* what_contains;
};

TEST(LoadConfig, BrokenFilesNameLineAndKey) {
  const std::vector<BadCase> cases = {
      {"typo in a key", "latitude_deg = 45.0", "latitude_deg = 45.0\nlatitud_deg = 1", 3,
       "site.latitud_deg", "unknown key"},
      {"missing latitude", "latitude_deg = 45.0", "height_m = 3", 1, "site.latitude_deg",
       "required"},
      {"latitude out of range", "latitude_deg = 45.0", "latitude_deg = 95.0", 2,
       "site.latitude_deg", "-90..90"},
      {"string for a number", "latitude_deg = 45.0", "latitude_deg = \"45\"", 2,
       "site.latitude_deg", "expected a number"},
      {"bad transport", "transport = \"modbus-tcp\"", "transport = \"modbus\"", 5,
       "table.transport", "not one of"},
      {"zero axis", "axis = [0, 0, 1]", "axis = [0, 0, 0]", 9, "table.axis.axis", "zero"},
      {"two components", "axis = [0, 0, 1]", "axis = [0, 1]", 9, "table.axis.axis", "3 components"},
      {"bad register type", "target = {register = 0, type = \"int32\"}",
       "target = {register = 0, type = \"int64\"}", 10, "table.axis.target.type", "not one of"},
      {"target must be holding", "target = {register = 0, type = \"int32\"}",
       "target = {register = 0, kind = \"input\", type = \"int32\"}", 10, "table.axis.target.kind",
       "holding"},
      {"register out of range", "command = {register = 4}", "command = {register = 70000}", 12,
       "table.axis.command.register", "0..65535"},
      {"status bit clash", "fault_bit = 1", "fault_bit = 0", 13, "table.axis.status.fault_bit",
       "differ"},
      {"missing encoder", "encoder = {register = 0, type = \"int32\"}\n", "", 7,
       "table.axis.encoder", "required"},
      {"tcp needs token", "[site]", "[daemon]\napi = \"tcp:0.0.0.0:8650\"\n\n[site]", 1,
       "daemon.token_file", "required"},
      {"bad api", "[site]", "[daemon]\napi = \"http://x\"\n\n[site]", 2, "daemon.api", "unix:PATH"},
      {"missing field quantity",
       "{quantity = \"gyro_z\", offset = 12, type = \"int16\", scale = 0.001}",
       "{quantity = \"gyro_x\", offset = 12, type = \"int16\", scale = 0.001}", 19,
       "imu.serial_frame", "gyro_z"},
      {"field past checksum", "offset = 12, type = \"int16\", scale",
       "offset = 13, type = \"int16\", scale", 28, "imu.serial_frame.field.offset", "checksum"},
      {"bad sync", "sync = \"AA55\"", "sync = \"AZ\"", 20, "imu.serial_frame.sync", "hex"},
      {"syntax error", "length = 15", "length = = 15", 21, "", "TOML syntax"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.name);
    const LocatedError e = error_of(replace(kMinimal, c.from, c.to));
    EXPECT_EQ(e.file(), "t.toml");
    EXPECT_EQ(e.line(), c.line) << e.what();
    EXPECT_EQ(e.key(), c.key) << e.what();
    EXPECT_NE(std::string(e.what()).find(c.what_contains), std::string::npos) << e.what();
  }
}

TEST(LoadConfig, CanSignalsAreChecked) {
  std::string text = example_text();
  // A 32-bit Intel signal starting at bit 40 runs past byte 8.
  text = replace(text, "quantity = \"acc_y\"\nframe = 0x101\nstart_bit = 32",
                 "quantity = \"acc_y\"\nframe = 0x101\nstart_bit = 40");
  const LocatedError e = error_of(text);
  EXPECT_EQ(e.key(), "imu.signal.length");
  EXPECT_NE(std::string(e.what()).find("8 bytes"), std::string::npos);

  std::string dup = replace(example_text(), "quantity = \"gyro_z\"", "quantity = \"gyro_y\"");
  EXPECT_NE(std::string(error_of(dup).what()).find("gyro_z"), std::string::npos);

  std::string std_id = replace(example_text(), "\nframe = 0x104", "\nframe = 0x800");
  EXPECT_EQ(error_of(std_id).key(), "imu.signal.frame");
}

TEST(LoadConfig, UnreadableFileIsALocatedError) {
  try {
    calstand::config::load_stand_config("/nonexistent/standd.toml");
    FAIL();
  } catch (const LocatedError& e) {
    EXPECT_EQ(e.file(), "/nonexistent/standd.toml");
    EXPECT_NE(std::string(e.what()).find("cannot read"), std::string::npos);
  }
}

TEST(LoadConfig, DbcSignalsAreMergedAndChecked) {
  // A DBC with five of the six quantities; [[imu.signal]] supplies gyro_z. The relative dbc
  // path is resolved against the config file's directory.
  const std::string dir = std::string(CALSTAND_BINARY_DIR) + "/tests/config";
  std::ofstream(dir + "/imu_test.dbc")
      << "VERSION \"\"\n\nBO_ 257 IMU_A: 8 IMU\n"
         " SG_ acc_x : 0|32@1- (1e-06,0) [-200|200] \"m/s2\" Vector__XXX\n"
         " SG_ acc_y : 32|32@1- (1e-06,0) [-200|200] \"m/s2\" Vector__XXX\n"
         "BO_ 258 IMU_B: 8 IMU\n"
         " SG_ acc_z : 0|32@1- (1e-06,0) [-200|200] \"m/s2\" Vector__XXX\n"
         " SG_ gyro_x : 32|32@1- (1e-07,0) [-200|200] \"rad/s\" Vector__XXX\n"
         "BO_ 259 IMU_C: 8 IMU\n"
         " SG_ gyro_y : 0|32@1- (1e-07,0) [-200|200] \"rad/s\" Vector__XXX\n";
  const std::string head = R"([site]
latitude_deg = 10
[table]
transport = "modbus-tcp"
[[table.axis]]
name = "yaw"
axis = [0, 0, 1]
target = {register = 0, type = "int32"}
encoder = {register = 0, type = "int32"}
command = {register = 4}
status = {register = 2, in_position_bit = 0, fault_bit = 1}
[imu]
transport = "slcan"
device = "/dev/ttyACM0"
dbc = "imu_test.dbc"
sample_frame = 0x103
)";
  const std::string gyro_z =
      "[[imu.signal]]\nquantity = \"gyro_z\"\nframe = 0x103\nstart_bit = 32\nlength = 32\n"
      "scale = 1e-7\n";
  std::ofstream(dir + "/dbc_ok.toml") << head << gyro_z;
  const auto c = calstand::config::load_stand_config(dir + "/dbc_ok.toml");
  EXPECT_EQ(c.imu.dbc, dir + "/imu_test.dbc");
  EXPECT_EQ(c.imu.sample_frame, 0x103u);

  std::ofstream(dir + "/dbc_missing.toml") << head;  // no gyro_z anywhere
  try {
    calstand::config::load_stand_config(dir + "/dbc_missing.toml");
    FAIL();
  } catch (const LocatedError& e) {
    EXPECT_EQ(e.line(), 15);
    EXPECT_EQ(e.key(), "imu.dbc");
    EXPECT_NE(std::string(e.what()).find("gyro_z"), std::string::npos) << e.what();
  }
}

TEST(LoadConfig, EveryMutationOfTheExampleIsParsedOrLocated) {
  // Delete each line in turn, and replace each value by a string, a table and a huge number:
  // the parser must either accept the result or throw a LocatedError with a line — never
  // another exception (a crash for standd's startup).
  const std::string text = example_text();
  std::vector<std::string> lines;
  std::stringstream in(text);
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  int located = 0, accepted = 0;
  auto attempt = [&](const std::vector<std::string>& ls, const std::string& what) {
    std::string t;
    for (const auto& l : ls) t += l + "\n";
    try {
      parse_stand_config(t, "m.toml");
      ++accepted;
    } catch (const LocatedError& e) {
      ++located;
      EXPECT_GT(e.line(), 0) << what << ": " << e.what();
    } catch (const std::exception& e) {
      ADD_FAILURE() << what << ": not a LocatedError: " << e.what();
    }
  };
  for (size_t i = 0; i < lines.size(); ++i) {
    auto ls = lines;
    ls.erase(ls.begin() + static_cast<long>(i));
    attempt(ls, "without line " + std::to_string(i + 1));
    const auto eq = lines[i].find(" = ");
    if (eq == std::string::npos || lines[i][0] == '#') continue;
    for (const char* v : {"\"x\"", "{}", "99999999999999999", "-1", "[1, \"a\"]", "nan"}) {
      ls = lines;
      ls[i] = lines[i].substr(0, eq) + " = " + v;
      attempt(ls, "line " + std::to_string(i + 1) + " = " + v);
    }
  }
  EXPECT_GT(located, 100);  // most mutations are caught
  EXPECT_GT(accepted, 10);  // comments, blank lines and optional keys may go
}

// ---- motion envelope and drive keys (continuous, max_accel_dps2, modulo_deg, reset,
// watchdog_bit, watchdog_ms) and the register cross-checks

TEST(LoadConfig, ExampleStatesTheMotionKeys) {
  const auto c = parse_stand_config(example_text(), "standd.example.toml");
  for (const auto& a : c.table.axes) {
    EXPECT_TRUE(a.continuous) << a.name;  // slip rings: no limits at all
    EXPECT_TRUE(std::isinf(a.min_deg) && a.min_deg < 0) << a.name;
    EXPECT_TRUE(std::isinf(a.max_deg) && a.max_deg > 0) << a.name;
    EXPECT_DOUBLE_EQ(a.max_accel_dps2, 120.0);
    ASSERT_TRUE(a.command.reset.has_value());
    EXPECT_EQ(*a.command.reset, 3);
    EXPECT_EQ(a.status.watchdog_bit, 3);
  }
  EXPECT_FALSE(c.table.axes[0].encoder_modulo_deg.has_value());
  EXPECT_EQ(c.table.axes[1].encoder_modulo_deg, 360.0);
  EXPECT_EQ(c.table.heartbeat->watchdog_ms, 1000);
}

TEST(LoadConfig, MotionKeysHaveTheirDocumentedDefaults) {
  const auto c = parse_stand_config(kMinimal, "t.toml");
  const auto& a = c.table.axes[0];
  EXPECT_FALSE(a.continuous);
  EXPECT_DOUBLE_EQ(a.min_deg, -180.0);
  EXPECT_DOUBLE_EQ(a.max_deg, 180.0);
  EXPECT_DOUBLE_EQ(a.max_accel_dps2, calstand::config::kDefaultMaxAccel_dps2);
  EXPECT_FALSE(a.command.reset.has_value());
  EXPECT_FALSE(a.status.watchdog_bit.has_value());
  EXPECT_FALSE(a.encoder_modulo_deg.has_value());
  const std::string hb =
      std::string(kMinimal) + "\n[table.heartbeat]\nregister = 100\nperiod_ms = 300\n";
  const auto h = parse_stand_config(hb, "t.toml");
  // 5 periods unless given; the default timeout_ms (1000) + 300 is below 1500.
  EXPECT_EQ(h.table.heartbeat->watchdog_ms, 1500);
}

TEST(LoadConfig, MotionKeysAreChecked) {
  const std::vector<BadCase> cases = {
      {"continuous with limits", "axis = [0, 0, 1]",
       "axis = [0, 0, 1]\ncontinuous = true\nmax_deg = 90.0", 11, "table.axis.max_deg",
       "no travel limits"},
      {"acceleration not positive", "axis = [0, 0, 1]", "axis = [0, 0, 1]\nmax_accel_dps2 = 0", 10,
       "table.axis.max_accel_dps2", "greater than 0"},
      {"reset equal to stop", "command = {register = 4}", "command = {register = 4, reset = 0}", 12,
       "table.axis.command.reset", "differ"},
      {"watchdog bit on the fault bit", "fault_bit = 1}", "fault_bit = 1, watchdog_bit = 1}", 13,
       "table.axis.status.watchdog_bit", "differ"},
      {"modulo out of range", "encoder = {register = 0, type = \"int32\"}",
       "encoder = {register = 0, type = \"int32\", modulo_deg = 0}", 11,
       "table.axis.encoder.modulo_deg", "0..3600"},
      {"single-turn encoder on a wide travel", "axis = [0, 0, 1]",
       "axis = [0, 0, 1]\nmin_deg = -720.0\nmax_deg = 720.0", 13, "table.axis.encoder",
       "single-turn"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.name);
    std::string text = replace(kMinimal, c.from, c.to);
    if (std::string(c.name) == "single-turn encoder on a wide travel")
      text = replace(text, "encoder = {register = 0, type = \"int32\"}",
                     "encoder = {register = 0, type = \"int32\", modulo_deg = 360.0}");
    const LocatedError e = error_of(text);
    EXPECT_EQ(e.line(), c.line) << e.what();
    EXPECT_EQ(e.key(), c.key) << e.what();
    EXPECT_NE(std::string(e.what()).find(c.what_contains), std::string::npos) << e.what();
  }
  // A single-turn encoder is fine on a continuous axis and on a travel of at most one turn.
  EXPECT_NO_THROW(parse_stand_config(
      replace(replace(kMinimal, "axis = [0, 0, 1]", "axis = [0, 0, 1]\ncontinuous = true"),
              "encoder = {register = 0, type = \"int32\"}",
              "encoder = {register = 0, type = \"int32\", modulo_deg = 360.0}"),
      "t.toml"));
}

// What the issue met on a foreign stand: a heartbeat on a rate register made the idle daemon
// spin the table; two axes sharing a target; a command register on a target. Each is refused
// with the line of the second key and the name and line of the first.
TEST(LoadConfig, WrittenRegistersMustNotOverlapAnother) {
  const std::string two_axes =
      replace(replace(kMinimal, "\n[imu]",
                      "rate = {register = 6, type = \"int32\"}\nmax_rate_dps = "
                      "10.0\n\n[[table.axis]]\nname = \"pitch\"\n"
                      "axis = [1, 0, 0]\ntarget = {register = 20, type = \"int32\"}\nencoder = "
                      "{register = 20, type = "
                      "\"int32\"}\ncommand = {register = 24}\nstatus = {register = 22, "
                      "in_position_bit = 0, fault_bit = 1}\n"
                      "\n[table.heartbeat]\nregister = 100\nperiod_ms = 200\n\n[imu]"),
              "transport = \"modbus-tcp\"", "transport = \"modbus-tcp\"\ntimeout_ms = 500");
  ASSERT_NO_THROW(parse_stand_config(two_axes, "t.toml"));
  struct Case {
    const char* name;
    std::string from, to;
    const char* key;
    const char* first;
  };
  const std::vector<Case> cases = {
      {"heartbeat on a rate register", "[table.heartbeat]\nregister = 100",
       "[table.heartbeat]\nregister = 7", "table.heartbeat.register",
       "table.heartbeat is also table.axis.rate of axis \"yaw\" (line 15)"},
      {"two axes share a target", "target = {register = 20, type", "target = {register = 1, type",
       "table.axis.target.register", "is also table.axis.target of axis \"yaw\" (line 11)"},
      {"command on a target", "command = {register = 24}", "command = {register = 21}",
       "table.axis.command.register", "is also table.axis.target of axis \"pitch\""},
      {"written over a holding status", "status = {register = 22, in_position_bit",
       "status = {register = 24, kind = \"holding\", in_position_bit", "table.axis.status.register",
       "is also table.axis.command of axis \"pitch\""},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.name);
    const LocatedError e = error_of(replace(two_axes, c.from, c.to));
    EXPECT_EQ(e.key(), c.key) << e.what();
    EXPECT_NE(std::string(e.what()).find(c.first), std::string::npos) << e.what();
    EXPECT_GT(e.line(), 0);
  }
  // Reading one register twice is no conflict, and a holding and an input register of the
  // same address are different registers.
  EXPECT_NO_THROW(parse_stand_config(replace(two_axes, "status = {register = 22, in_position_bit",
                                             "status = {register = 2, in_position_bit"),
                                     "t.toml"));
}

TEST(LoadConfig, HeartbeatMustFitTheDrivesWatchdog) {
  const std::string hb =
      replace(kMinimal, "\n[imu]",
              "\n[table.heartbeat]\nregister = 100\nperiod_ms = 200\nwatchdog_ms = 1000\n\n[imu]");
  // timeout_ms defaults to 1000: 1000 + 200 ≥ 1000.
  const LocatedError e = error_of(hb);
  EXPECT_EQ(e.key(), "table.heartbeat.watchdog_ms") << e.what();
  EXPECT_NE(std::string(e.what()).find("table.timeout_ms (1000)"), std::string::npos) << e.what();
  EXPECT_NO_THROW(parse_stand_config(
      replace(hb, "transport = \"modbus-tcp\"", "transport = \"modbus-tcp\"\ntimeout_ms = 500"),
      "t.toml"));
}

// [daemon] log_format: "text" unless set; "json" turns on JSON lines; anything else is refused
// at its line, naming both choices.
TEST(LoadConfig, LogFormatIsTextOrJson) {
  using calstand::config::LogFormat;
  EXPECT_EQ(parse_stand_config(kMinimal, "t.toml").daemon.log_format, LogFormat::text);
  EXPECT_EQ(parse_stand_config(example_text(), "standd.example.toml").daemon.log_format,
            LogFormat::text);
  const auto with = [](const std::string& line) {
    return replace(kMinimal, "[site]", "[daemon]\n" + line + "\n\n[site]");
  };
  EXPECT_EQ(parse_stand_config(with("log_format = \"json\""), "t.toml").daemon.log_format,
            LogFormat::json);
  EXPECT_EQ(parse_stand_config(with("log_format = \"text\""), "t.toml").daemon.log_format,
            LogFormat::text);
  const std::vector<std::pair<std::string, std::string>> bad = {
      {"log_format = \"JSON\"", "\"JSON\" is not one of \"json\", \"text\""},
      {"log_format = \"\"", "is not one of"},
      {"log_format = 1", "string"},
  };
  for (const auto& [line, what] : bad) {
    SCOPED_TRACE(line);
    const LocatedError e = error_of(with(line));
    EXPECT_EQ(e.line(), 2) << e.what();
    EXPECT_EQ(e.key(), "daemon.log_format") << e.what();
    EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
  }
}
