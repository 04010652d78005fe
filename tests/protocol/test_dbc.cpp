// DBC subset parser: a vendor-style file, the bit layouts it implies, and located errors.
#include <gtest/gtest.h>

#include "common/located_error.hpp"
#include "protocol/can_signal.hpp"
#include "protocol/dbc.hpp"

namespace calstand::protocol {
namespace {

// Modelled on a vendor IMU file: Intel accelerometers, Motorola gyroscopes in an extended
// frame, a multiplexed diagnostics frame, and the usual clutter a DBC editor writes.
constexpr const char* kImuDbc = R"(VERSION ""

NS_ :
    CM_
    BA_DEF_

BS_:

BU_: IMU HOST

BO_ 256 IMU_ACC: 8 IMU
 SG_ ACC_X : 0|16@1- (0.001,0) [-32.768|32.767] "m/s2" HOST
 SG_ ACC_Y : 16|16@1- (0.001,0) [-32.768|32.767] "m/s2" HOST
 SG_ ACC_Z : 32|16@1- (0.001,+0.5) [-32.768|32.767] "m/s2" HOST
 SG_ CNT : 48|8@1+ (1,0) [0|255] "" HOST

BO_ 2566848513 IMU_GYRO: 8 IMU
 SG_ GYRO_X : 7|16@0- (1e-4,0) [-3.2768|3.2767] "rad/s" HOST
 SG_ GYRO_Y : 23|16@0- (1e-4,0) [-3.2768|3.2767] "rad/s" HOST
 SG_ GYRO_Z : 39|16@0- (1e-4,0) [-3.2768|3.2767] "rad/s" HOST
 SG_ TEMP : 55|8@0- (0.5,20) [-44|83.5] "degC" HOST

BO_ 512 IMU_DIAG: 8 IMU
 SG_ DiagMux M : 0|8@1+ (1,0) [0|255] "" HOST
 SG_ DiagA m0 : 8|16@1+ (1,0) [0|65535] "" HOST

CM_ SG_ 256 ACC_X "Specific force along x";
BA_ "GenMsgCycleTime" BO_ 256 1;
VAL_ 512 DiagMux 0 "A" 1 "B" ;
)";

TEST(Dbc, ParsesMessagesAndSignals) {
  const DbcFile f = parse_dbc(kImuDbc, "imu.dbc");
  ASSERT_EQ(f.messages.size(), 3u);
  EXPECT_EQ(f.messages[0].id, 256u);
  EXPECT_FALSE(f.messages[0].extended);
  ASSERT_EQ(f.messages[0].signals.size(), 4u);
  // 2566848513 = 0x80000000 | 0x18FF0001: an extended id.
  EXPECT_EQ(f.messages[1].id, 0x18FF0001u);
  EXPECT_TRUE(f.messages[1].extended);
  const DbcSignal& gz = f.messages[1].signals[2];
  EXPECT_EQ(gz.name, "GYRO_Z");
  EXPECT_EQ(gz.start_bit, 39);
  EXPECT_EQ(gz.byte_order, ByteOrder::big);
  EXPECT_TRUE(gz.is_signed);
  EXPECT_DOUBLE_EQ(gz.factor, 1e-4);
  EXPECT_DOUBLE_EQ(f.messages[0].signals[2].offset, 0.5);
  EXPECT_EQ(gz.unit, "rad/s");
  EXPECT_TRUE(f.messages[2].signals[1].multiplexed);
  EXPECT_FALSE(f.messages[2].signals[0].multiplexed);
  EXPECT_EQ(f.notes.size(), 2u);
  EXPECT_NE(f.notes[1].find("imu.dbc:25"), std::string::npos) << f.notes[1];
}

TEST(Dbc, MapsNamesToQuantitiesAndDecodesAFrame) {
  const DbcFile f = parse_dbc(kImuDbc, "imu.dbc");
  const auto sigs =
      dbc_signals(f, "imu.dbc", {{"CNT", Quantity::counter}, {"TEMP", Quantity::temperature}});
  ASSERT_EQ(sigs.size(), 8u);  // six axes by their names, two by the map; Diag* unmapped
  // The gyro frame built by hand: GYRO_X = 0x0102 (big-endian in bytes 0–1) = 258 · 1e-4,
  // GYRO_Z = 0xFFFF = −1 → −1e-4, TEMP byte 6 = 0xFC = −4 → −4·0.5 + 20 = 18.
  CanFrame g{0x18FF0001, true, false, 8, {0x01, 0x02, 0, 0, 0xFF, 0xFF, 0xFC, 0}};
  for (const CanSignalSpec& s : sigs) {
    if (s.quantity == Quantity::gyro_x) {
      EXPECT_DOUBLE_EQ(extract_signal(g, s), 258e-4);
    }
    if (s.quantity == Quantity::gyro_z) {
      EXPECT_DOUBLE_EQ(extract_signal(g, s), -1e-4);
    }
    if (s.quantity == Quantity::temperature) {
      EXPECT_DOUBLE_EQ(extract_signal(g, s), 18.0);
    }
    if (s.quantity == Quantity::acc_z) {
      EXPECT_EQ(s.frame_id, 256u);
      CanFrame a{256, false, false, 8, {0, 0, 0, 0, 0xE8, 0x03, 0, 0}};  // 1000 · 0.001 + 0.5
      EXPECT_DOUBLE_EQ(extract_signal(a, s), 1.5);
    }
  }
}

struct BadDbc {
  const char* text;
  int line;
  const char* fragment;
};

TEST(Dbc, ErrorsNameFileLineAndSignal) {
  const std::vector<BadDbc> table = {
      {"BO_ 256 A: 8 X\n SG_ S : 0|16@2+ (1,0) [0|1] \"\" X\n", 2, "SG_ S: byte order"},
      {"BO_ 256 A: 8 X\n SG_ S : 0|16@1* (1,0) [0|1] \"\" X\n", 2, "sign"},
      {"BO_ 256 A: 8 X\n SG_ S : 60|16@1+ (1,0) [0|1] \"\" X\n", 2, "past the 8th byte"},
      {"BO_ 256 A: 8 X\n SG_ S : 0|16@1+ (0,0) [0|1] \"\" X\n", 2, "scale"},
      {"BO_ 256 A: 8 X\n SG_ S : 0|16@1+ (1,0) [0|1] \"unit X\n", 2, "unterminated"},
      {"\n\nBO_ 4096 A: 8 X\n", 3, "0x7FF"},
      {"BO_ 256 A: 9 X\n", 1, "dlc 9"},
      {" SG_ S : 0|16@1+ (1,0) [0|1] \"\" X\n", 1, "outside a BO_"},
      {"BO_ 256 A: 8 X\n SG_ S : 0|16@1+ (1 0) [0|1] \"\" X\n", 2, "expected ','"},
      {"BO_ 256 A: 8 X\n SG_ S x3 : 0|16@1+ (1,0) [0|1] \"\" X\n", 2, "multiplexer"},
  };
  for (const BadDbc& b : table) {
    try {
      (void)parse_dbc(b.text, "bad.dbc");
      ADD_FAILURE() << "accepted: " << b.text;
    } catch (const LocatedError& e) {
      EXPECT_EQ(e.line(), b.line) << e.what();
      EXPECT_EQ(e.file(), "bad.dbc");
      EXPECT_NE(std::string(e.what()).find(b.fragment), std::string::npos) << e.what();
    }
  }
}

TEST(Dbc, MappingErrors) {
  const DbcFile f = parse_dbc(kImuDbc, "imu.dbc");
  // DiagA is multiplexed: mapping it is refused at its line.
  try {
    (void)dbc_signals(f, "imu.dbc", {{"DiagA", Quantity::counter}});
    ADD_FAILURE();
  } catch (const LocatedError& e) {
    EXPECT_EQ(e.line(), 25);
  }
  // Two signals for acc_x.
  EXPECT_THROW((void)dbc_signals(f, "imu.dbc", {{"ACC_Y", Quantity::acc_x}}), LocatedError);
  // A signal beyond the message's dlc.
  const DbcFile shortmsg =
      parse_dbc("BO_ 1 A: 2 X\n SG_ acc_x : 16|16@1- (1,0) [0|0] \"\" X\n", "s.dbc");
  EXPECT_THROW((void)dbc_signals(shortmsg, "s.dbc"), LocatedError);
}

}  // namespace
}  // namespace calstand::protocol
