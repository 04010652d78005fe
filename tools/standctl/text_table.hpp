#pragma once
// TextTable: the readable tables of standctl (sessions, ports, axes, parameters): columns
// padded to their widest cell, a header row, two spaces between columns. Cells are plain
// UTF-8; width counts code points so that "°" and "σ" do not skew the columns.

#include <string>
#include <vector>

namespace calstand::standctl {

class TextTable {
 public:
  explicit TextTable(std::vector<std::string> header) : header_(std::move(header)) {}
  void add(std::vector<std::string> row) { rows_.push_back(std::move(row)); }
  bool empty() const { return rows_.empty(); }
  std::string str() const;

 private:
  std::vector<std::string> header_;
  std::vector<std::vector<std::string>> rows_;
};

// Seconds as "1h02m", "3m05s", "42s".
std::string format_duration(double seconds);
// A number for a table cell: %.6g, or "-" for null.
std::string format_number(double value);

}  // namespace calstand::standctl
