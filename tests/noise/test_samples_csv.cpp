// Raw-sample CSV (formats/samples_csv.hpp): columns by name, round trip, located errors.
#include <gtest/gtest.h>

#include <random>
#include <string>
#include <vector>

#include "common/located_error.hpp"
#include "formats/samples_csv.hpp"

using calstand::LocatedError;
using namespace calstand::formats;

TEST(SamplesCsv, ColumnsByNameInAnyOrderWithExtrasAndComments) {
  const std::string text =
      "# recorded by standd, seed 1\n"
      "gyro_z,extra,t,acc_x,acc_y,acc_z,gyro_x,gyro_y\n"
      "6,x,0.0,1,2,3,4,5\n"
      "\n"
      "16, y ,0.01,11,12,13,14,15\r\n";
  const SampleTable t = parse_samples_csv(text, "s.csv");
  ASSERT_EQ(t.rows, 2u);
  for (std::size_t c = 0; c < 7; ++c) {
    EXPECT_EQ(t.at(0, c), c == 0 ? 0.0 : static_cast<double>(c));
    EXPECT_EQ(t.at(1, c), c == 0 ? 0.01 : static_cast<double>(10 + c));
  }
}

TEST(SamplesCsv, WriteThenParseIsExact) {
  std::mt19937_64 rng(5);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<double> d(7 * 100);
  for (std::size_t i = 0; i < 100; ++i) {
    d[i * 7] = static_cast<double>(i) / 3.0;
    for (std::size_t c = 1; c < 7; ++c) d[i * 7 + c] = g(rng) * 1e-3;
  }
  const SampleTable t = parse_samples_csv(write_samples_csv(d.data(), 100), "rt.csv");
  EXPECT_EQ(t.data, d);  // shortest round-trip formatting: bit-exact
}

TEST(SamplesCsv, ErrorsNameFileLineAndColumn) {
  auto message = [](const std::string& text) {
    try {
      (void)parse_samples_csv(text, "e.csv");
    } catch (const LocatedError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  const std::string h = "t,acc_x,acc_y,acc_z,gyro_x,gyro_y,gyro_z\n";
  EXPECT_EQ(message(h + "0,1,2,3,4,5,6\n0.1,1,2,,4,5,6\n"),
            "e.csv:3: acc_z: '' is not a finite number");
  EXPECT_EQ(message(h + "0,1,2,3,4,5,nan\n"), "e.csv:2: gyro_z: 'nan' is not a finite number");
  EXPECT_EQ(
      message(h + "1,1,2,3,4,5,6\n0.5,1,2,3,4,5,6\n").rfind("e.csv:3: t: time goes backwards", 0),
      0u);
  EXPECT_EQ(message(h + "0,1,2,3,4,5\n"), "e.csv:2: expected 7 cells as in the header, found 6");
  EXPECT_EQ(message("t,acc_x,acc_x,acc_y,acc_z,gyro_x,gyro_y,gyro_z\n"),
            "e.csv:1: acc_x: column named twice");
  EXPECT_EQ(message("# only a comment\n"), "e.csv: no header row");
  EXPECT_EQ(message("t,acc_x\n").rfind("e.csv:1: acc_y: missing column", 0), 0u);
}
