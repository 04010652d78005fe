#pragma once
// The one CSV line rule of calstand's files (samples.csv, positions.csv): cells are separated
// by ',' and never quoted (no field holds a comma); each cell, and each line before it is
// split, loses its blanks, tabs and carriage returns at both ends, so that CRLF files,
// "1.0, 2.0" and a spreadsheet's "\t1.0" read the same. Inner blanks stay ("rate 1").

#include <string_view>
#include <vector>

namespace calstand {

// `s` without ' ', '\t' and '\r' at either end.
std::string_view trim_csv_blanks(std::string_view s);

// The cells of `line`, each trimmed, into `cells` (cleared first; its capacity is reused from
// line to line). An empty line is one empty cell; "a," is "a" and "".
void split_csv_line(std::string_view line, std::vector<std::string_view>& cells);

}  // namespace calstand
