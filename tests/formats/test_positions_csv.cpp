// positions.csv parsing: both attitude forms, round trip, and located errors.
#include <gtest/gtest.h>

#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "calibration/attitude.hpp"
#include "common/located_error.hpp"
#include "formats/positions_csv.hpp"

using namespace calstand;
using namespace calstand::calibration;
using calstand::formats::parse_positions_csv;
using calstand::formats::write_positions_csv;

namespace {

// The message of the LocatedError the text raises ("" if none).
std::string error_of(const std::string& text) {
  try {
    parse_positions_csv(text, "p.csv");
  } catch (const LocatedError& e) {
    return e.what();
  }
  return "";
}

const char* kMinimal =
    "qw,qx,qy,qz,acc_x,acc_y,acc_z,gyro_x,gyro_y,gyro_z\n"
    "1,0,0,0,0.01,-0.02,9.81,1e-5,5e-5,6e-5\n"
    "0,1,0,0,0.01,0.02,-9.80,1e-5,-5e-5,-6e-5\n";

}  // namespace

TEST(PositionsCsv, MinimalQuaternionFile) {
  const Positions p = parse_positions_csv(kMinimal, "p.csv");
  ASSERT_EQ(p.size(), 2u);
  EXPECT_EQ(p[0].index, 0);
  EXPECT_EQ(p[1].index, 1);
  EXPECT_EQ(p[0].kind, StepKind::static_step);
  EXPECT_DOUBLE_EQ(p[0].acc_mean_mps2.z(), 9.81);
  EXPECT_DOUBLE_EQ(p[1].gyro_mean_radps.y(), -5e-5);
  EXPECT_DOUBLE_EQ(p[1].q_encoder.b, 1.0);
  EXPECT_FALSE(p[0].q_commanded);
  EXPECT_FALSE(p[0].acc_std_mps2);
}

TEST(PositionsCsv, EulerKrylovColumnsAnyOrderUnknownIgnored) {
  const std::string text =
      "# recorded by hand\n"
      "gyro_z,acc_x,comment,gamma_deg,alpha_deg,beta_deg,acc_y,acc_z,gyro_x,gyro_y,kind,rate_x,"
      "rate_y,rate_z\n"
      "\n"
      "0.5,0,hello,30,10,20,0,9.8,0,0,rate,0,0,0.5\r\n";
  const Positions p = parse_positions_csv(text, "h.csv");
  ASSERT_EQ(p.size(), 1u);
  const Quaternion q = quaternion_from_euler_krylov(10 * kDegToRad, 20 * kDegToRad, 30 * kDegToRad);
  EXPECT_NEAR(p[0].q_encoder.a, q.a, 1e-15);
  EXPECT_NEAR(p[0].q_encoder.d, q.d, 1e-15);
  EXPECT_EQ(p[0].kind, StepKind::rate_step);
  EXPECT_DOUBLE_EQ(p[0].rate_body_radps.z(), 0.5);
  EXPECT_DOUBLE_EQ(p[0].gyro_mean_radps.z(), 0.5);
}

TEST(PositionsCsv, RoundTripIsExact) {
  std::mt19937_64 rng(42);
  std::normal_distribution<double> n(0.0, 1.0);
  Positions in;
  for (int i = 0; i < 30; ++i) {
    Position p;
    p.index = i + 100;
    p.kind = i % 3 == 0 ? StepKind::rate_step : StepKind::static_step;
    p.t_start_s = 10.0 * i + n(rng);
    p.t_end_s = p.t_start_s + 5.0;
    p.samples = 1000 + i;
    p.cmd_deg["outer"] = 90.0 * i;
    p.enc_deg["outer"] = 90.0 * i + 1e-4 * n(rng);
    if (i % 2) p.cmd_deg["inner"] = 45.0;
    p.q_encoder = normalized({n(rng), n(rng), n(rng), n(rng)});
    if (i % 4) p.q_commanded = normalized({n(rng), n(rng), n(rng), n(rng)});
    if (p.kind == StepKind::rate_step) p.rate_body_radps = Eigen::Vector3d(n(rng), n(rng), n(rng));
    p.acc_mean_mps2 = Eigen::Vector3d(n(rng), n(rng), n(rng)) * 9.8;
    p.gyro_mean_radps = Eigen::Vector3d(n(rng), n(rng), n(rng)) * 1e-3;
    if (i % 5) p.acc_std_mps2 = Eigen::Vector3d(1e-3, 2e-3, 3e-3) * (1 + i);
    if (i % 5) p.gyro_std_radps = Eigen::Vector3d(1e-4, 2e-4, 3e-4);
    in.push_back(p);
  }
  const std::string text = write_positions_csv(in, {"outer", "inner"});
  const Positions out = parse_positions_csv(text, "rt.csv");
  ASSERT_EQ(out.size(), in.size());
  for (std::size_t i = 0; i < in.size(); ++i) {
    const Position &a = in[i], &b = out[i];
    EXPECT_EQ(a.index, b.index);
    EXPECT_EQ(a.kind, b.kind);
    EXPECT_EQ(a.samples, b.samples);
    EXPECT_EQ(a.t_start_s, b.t_start_s);
    EXPECT_EQ(a.cmd_deg, b.cmd_deg);
    EXPECT_EQ(a.enc_deg, b.enc_deg);
    // Normalising an already unit quaternion may move the last bits (a few ulp of ~1).
    EXPECT_NEAR(a.q_encoder.c, b.q_encoder.c, 1e-15);
    EXPECT_EQ(a.q_commanded.has_value(), b.q_commanded.has_value());
    EXPECT_EQ(a.rate_body_radps, b.rate_body_radps);
    EXPECT_EQ(a.acc_mean_mps2, b.acc_mean_mps2);
    EXPECT_EQ(a.gyro_mean_radps, b.gyro_mean_radps);
    EXPECT_EQ(a.acc_std_mps2.has_value(), b.acc_std_mps2.has_value());
    if (a.acc_std_mps2) {
      EXPECT_EQ(*a.acc_std_mps2, *b.acc_std_mps2);
    }
  }
}

TEST(PositionsCsv, BadNumberNamesLineAndColumn) {
  const std::string text =
      "qw,qx,qy,qz,acc_x,acc_y,acc_z,gyro_x,gyro_y,gyro_z\n"
      "1,0,0,0,0.01,-0.02,9.81,1e-5,5e-5,6e-5\n"
      "1,0,0,0,0.01,-0.02,9.8x1,1e-5,5e-5,6e-5\n";
  EXPECT_EQ(error_of(text), "p.csv:3: acc_z: '9.8x1' is not a number");
}

TEST(PositionsCsv, MalformedInputsAreLocated) {
  EXPECT_EQ(error_of(""), "p.csv: empty file: no header row");
  EXPECT_EQ(error_of("# only a comment\n\n"), "p.csv: empty file: no header row");
  EXPECT_EQ(error_of("qw,qx,qy,qz,acc_x,acc_y,acc_z,gyro_x,gyro_y,gyro_z\n"),
            "p.csv:1: no data rows after the header");
  EXPECT_EQ(error_of("qw,qx,qy,qz,acc_x,acc_y,gyro_x,gyro_y,gyro_z\n1,0,0,0,1,2,3,4,5\n"),
            "p.csv:1: acc_z: missing (its group of columns is incomplete)");
  EXPECT_EQ(error_of("acc_x,acc_y,acc_z,gyro_x,gyro_y,gyro_z\n1,2,3,4,5,6\n"),
            "p.csv:1: qw: missing: the attitude needs qw,qx,qy,qz or alpha_deg,beta_deg,gamma_deg");
  EXPECT_EQ(error_of("qw,qx,qy,qz,acc_x,acc_y,acc_z,gyro_x,gyro_y,gyro_z\n1,0,0,0,1,2,3,4,5\n"),
            "p.csv:2: expected 10 fields as in the header, found 9");
  EXPECT_EQ(error_of("qw,qx,qy,qz,acc_x,acc_y,acc_z,gyro_x,gyro_y,gyro_z\n1,0,0,0,1,,3,4,5,6\n"),
            "p.csv:2: acc_y: empty while the rest of its group is given");
  EXPECT_EQ(error_of("qw,qx,qy,qz,acc_x,acc_y,acc_z,gyro_x,gyro_y,gyro_z\n0.5,0,0,0,1,2,3,4,5,6\n"),
            "p.csv:2: qw: quaternion norm 0.500000 is not 1 (within 1e-3)");
  EXPECT_EQ(
      error_of(
          "kind,qw,qx,qy,qz,acc_x,acc_y,acc_z,gyro_x,gyro_y,gyro_z\nspin,1,0,0,0,1,2,3,4,5,6\n"),
      "p.csv:2: kind: 'spin' is neither static nor rate");
  EXPECT_EQ(
      error_of(
          "kind,qw,qx,qy,qz,acc_x,acc_y,acc_z,gyro_x,gyro_y,gyro_z\nrate,1,0,0,0,1,2,3,4,5,6\n"),
      "p.csv:2: rate_x: missing: a rate step needs rate_x,rate_y,rate_z");
  EXPECT_EQ(error_of("qw,qx,qy,qz,acc_x,acc_y,acc_z,gyro_x,gyro_y,gyro_z\n1,0,0,0,nan,2,3,4,5,6\n"),
            "p.csv:2: acc_x: 'nan' is not a finite number");
  EXPECT_EQ(error_of("qw,qw,qy,qz,acc_x,acc_y,acc_z,gyro_x,gyro_y,gyro_z\n"),
            "p.csv:1: qw: duplicate column");
  EXPECT_EQ(
      error_of(
          "samples,qw,qx,qy,qz,acc_x,acc_y,acc_z,gyro_x,gyro_y,gyro_z\n1.5,1,0,0,0,1,2,3,4,5,6\n"),
      "p.csv:2: samples: '1.5' is not an integer");
}

// A file may hold one triad's means only (issue 14): the other triad is marked absent, and a
// column is required only where it is needed (an accelerometer-only file needs no rate_*).
TEST(PositionsCsv, SingleTriadFiles) {
  const Positions acc = parse_positions_csv(
      "kind,qw,qx,qy,qz,acc_x,acc_y,acc_z\n"
      "static,1,0,0,0,0.01,-0.02,9.81\n"
      "rate,0,1,0,0,0.01,0.02,-9.80\n",
      "a.csv");
  ASSERT_EQ(acc.size(), 2u);
  EXPECT_TRUE(acc[0].has_acc);
  EXPECT_FALSE(acc[0].has_gyro);
  EXPECT_DOUBLE_EQ(acc[1].acc_mean_mps2.z(), -9.80);
  const Positions gyro = parse_positions_csv(
      "qw,qx,qy,qz,gyro_x,gyro_y,gyro_z,gyro_std_x,gyro_std_y,gyro_std_z,samples\n"
      "1,0,0,0,1e-5,5e-5,6e-5,1e-3,1e-3,1e-3,100\n",
      "g.csv");
  ASSERT_EQ(gyro.size(), 1u);
  EXPECT_FALSE(gyro[0].has_acc);
  EXPECT_TRUE(gyro[0].has_gyro);
  EXPECT_DOUBLE_EQ(gyro[0].gyro_mean_radps.y(), 5e-5);
  ASSERT_TRUE(gyro[0].gyro_std_radps.has_value());
  // The writer leaves out the absent triad's columns, so the file reads back the same.
  const Positions again = parse_positions_csv(write_positions_csv(gyro, {}), "rt.csv");
  EXPECT_FALSE(again[0].has_acc);
  EXPECT_EQ(again[0].gyro_mean_radps, gyro[0].gyro_mean_radps);
}

TEST(PositionsCsv, SingleTriadErrorsAreLocated) {
  EXPECT_EQ(
      error_of("qw,qx,qy,qz,acc_x,acc_y,acc_z\n1,0,0,0,0.01,-0.02,9.81\n1,0,0,0,0.01,9.8.1,9.81\n"),
      "p.csv:3: acc_y: '9.8.1' is not a number");
  EXPECT_EQ(error_of("qw,qx,qy,qz,gyro_x,gyro_y,gyro_z\n1,0,0,0,1e-5,,6e-5\n"),
            "p.csv:2: gyro_y: empty while the rest of its group is given");
  EXPECT_EQ(error_of("kind,qw,qx,qy,qz,gyro_x,gyro_y,gyro_z\nrate,1,0,0,0,1,2,3\n"),
            "p.csv:2: rate_x: missing: a rate step needs rate_x,rate_y,rate_z");
  EXPECT_EQ(error_of("qw,qx,qy,qz,gyro_x,gyro_y\n1,0,0,0,1,2\n"),
            "p.csv:1: gyro_z: missing (its group of columns is incomplete)");
  EXPECT_EQ(error_of("qw,qx,qy,qz,t_start\n1,0,0,0,0\n"),
            "p.csv:1: acc_x: missing: the means of at least one triad are needed "
            "(acc_x,acc_y,acc_z or gyro_x,gyro_y,gyro_z)");
}

// Cells are read with fast_float where it agrees with std::from_chars and with
// std::from_chars where it would not (positions_csv.cpp): the values of random numbers of every
// magnitude and length, and the verdicts on zeros, subnormals, over- and underflows, must be
// std::from_chars's, which the test takes as the truth.
TEST(PositionsCsv, NumbersAreWhatFromCharsReads) {
  std::mt19937_64 rng(20261224);
  std::uniform_real_distribution<double> mantissa(-10.0, 10.0);
  std::uniform_int_distribution<int> exponent(-300, 300), digits(1, 17);
  std::string text = "qw,qx,qy,qz,acc_x,acc_y,acc_z,gyro_x,gyro_y,gyro_z\n";
  std::vector<double> truth;
  for (int i = 0; i < 2000; ++i) {
    char cell[64];
    std::snprintf(cell, sizeof cell, "%.*g", digits(rng),
                  mantissa(rng) * std::pow(10.0, exponent(rng)));
    double x = 0.0;
    std::from_chars(cell, cell + std::strlen(cell), x);
    truth.push_back(x);
    text += std::string("1,0,0,0,") + cell + ",-0.02,9.81,1e-5,5e-5,6e-5\n";
  }
  const Positions p = parse_positions_csv(text, "p.csv");
  ASSERT_EQ(p.size(), truth.size());
  for (std::size_t i = 0; i < truth.size(); ++i) EXPECT_EQ(p[i].acc_mean_mps2.x(), truth[i]) << i;

  const auto acc_x = [](const std::string& cell) {
    const std::string row = "qw,qx,qy,qz,acc_x,acc_y,acc_z,gyro_x,gyro_y,gyro_z\n1,0,0,0," + cell +
                            ",-0.02,9.81,1e-5,5e-5,6e-5\n";
    const std::string error = error_of(row);
    return error.empty() ? std::to_string(parse_positions_csv(row, "p.csv")[0].acc_mean_mps2.x())
                         : error;
  };
  for (const char* zero : {"0", "0.000", "0e-999", "+0.0"})
    EXPECT_EQ(acc_x(zero), "0.000000") << zero;
  EXPECT_EQ(acc_x("-0"), "-0.000000");
  EXPECT_EQ(acc_x("4e-320"), std::to_string(4e-320));
  EXPECT_EQ(acc_x("+1.5"), "1.500000");
  for (const char* over : {"1e400", "-1e400", "1e-400", "-2.5e-999"})
    EXPECT_NE(acc_x(over).find("is out of range"), std::string::npos) << over;
  for (const char* word : {"inf", "-inf", "nan"})
    EXPECT_NE(acc_x(word).find("is not a finite number"), std::string::npos) << word;
  for (const char* bad : {"1.5x", "0x10", "1e", "--1", "+"})
    EXPECT_NE(acc_x(bad).find("is not a number"), std::string::npos) << bad;
}
