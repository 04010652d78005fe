// split_csv_line / trim_csv_blanks: the one cell rule of samples.csv and positions.csv.

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "common/csv_split.hpp"

namespace calstand {
namespace {

std::vector<std::string> split(std::string_view line) {
  std::vector<std::string_view> cells;
  split_csv_line(line, cells);
  return {cells.begin(), cells.end()};
}

using Cells = std::vector<std::string>;

TEST(CsvSplit, CellsLoseBlanksTabsAndCrAtBothEnds) {
  EXPECT_EQ(split("t, acc_x ,\tgyro_z\r"), (Cells{"t", "acc_x", "gyro_z"}));
  EXPECT_EQ(split("\r1.5,\r2\t"), (Cells{"1.5", "2"}));
  EXPECT_EQ(trim_csv_blanks(" \t\r x y \r\t "), "x y");  // inner blanks stay
}

TEST(CsvSplit, EmptyCellsAreKept) {
  EXPECT_EQ(split(""), (Cells{""}));
  EXPECT_EQ(split("a,"), (Cells{"a", ""}));
  EXPECT_EQ(split(",,"), (Cells{"", "", ""}));
  EXPECT_EQ(split(" , "), (Cells{"", ""}));
}

TEST(CsvSplit, QuotesAreNotSpecial) { EXPECT_EQ(split("\"a,b\""), (Cells{"\"a", "b\""})); }

// The split scans sixteen bytes at a time with a scalar tail: commas at every position
// relative to those chunks, lines of every length up to five chunks, against a cell-by-cell
// reference written here.
TEST(CsvSplit, CommasAtEveryOffsetOfTheScan) {
  for (std::size_t length = 0; length <= 80; ++length)
    for (std::size_t period = 1; period <= 19; ++period) {
      std::string line(length, 'x');
      for (std::size_t i = period - 1; i < length; i += period) line[i] = ',';
      if (length > 2) line[length / 2] = ' ';  // a blank to trim somewhere
      Cells expected;
      std::string cell;
      for (char c : line + ",") {
        if (c != ',') {
          cell += c;
          continue;
        }
        expected.push_back(std::string(trim_csv_blanks(cell)));
        cell.clear();
      }
      EXPECT_EQ(split(line), expected) << "'" << line << "'";
    }
}

TEST(CsvSplit, ReusesTheVector) {
  std::vector<std::string_view> cells;
  split_csv_line("1,2,3,4", cells);
  split_csv_line("5", cells);
  ASSERT_EQ(cells.size(), 1u);
  EXPECT_EQ(cells[0], "5");
}

}  // namespace
}  // namespace calstand
