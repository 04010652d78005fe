// Raw-sample CSV reader and writer; see samples_csv.hpp.
#include "formats/samples_csv.hpp"

#include <charconv>
#include <cmath>
#include <map>

#include "common/csv_split.hpp"
#include "common/located_error.hpp"

namespace calstand::formats {

SampleTable parse_samples_csv(std::string_view text, const std::string& filename) {
  SampleTable table;
  std::array<int, 7> col{};
  col.fill(-1);
  bool have_header = false;
  std::size_t header_cells = 0;
  int line_no = 0;
  std::size_t pos = 0;
  double t_prev = -INFINITY;
  std::vector<std::string_view> cells;  // reused from line to line
  while (pos <= text.size()) {
    const std::size_t nl = text.find('\n', pos);
    const std::string_view raw =
        text.substr(pos, nl == std::string_view::npos ? std::string_view::npos : nl - pos);
    pos = nl == std::string_view::npos ? text.size() + 1 : nl + 1;
    ++line_no;
    const std::string_view line = trim_csv_blanks(raw);
    if (line.empty() || line.front() == '#') continue;
    split_csv_line(line, cells);
    if (!have_header) {
      std::map<std::string_view, int> seen;
      for (std::size_t i = 0; i < cells.size(); ++i) {
        if (seen.count(cells[i]) != 0)
          throw LocatedError(filename, line_no, std::string(cells[i]), "column named twice");
        seen[cells[i]] = static_cast<int>(i);
      }
      for (std::size_t c = 0; c < 7; ++c) {
        const auto it = seen.find(kSampleColumns[c]);
        if (it == seen.end())
          throw LocatedError(
              filename, line_no, kSampleColumns[c],
              "missing column (need t, acc_x, acc_y, acc_z, gyro_x, gyro_y, gyro_z)");
        col[c] = it->second;
      }
      header_cells = cells.size();
      have_header = true;
      continue;
    }
    if (cells.size() != header_cells)
      throw LocatedError(filename, line_no, "",
                         "expected " + std::to_string(header_cells) +
                             " cells as in the header, found " + std::to_string(cells.size()));
    for (std::size_t c = 0; c < 7; ++c) {
      const std::string_view cell = cells[static_cast<std::size_t>(col[c])];
      double v = 0.0;
      const auto [end, ec] = std::from_chars(cell.data(), cell.data() + cell.size(), v);
      if (cell.empty() || ec != std::errc() || end != cell.data() + cell.size() ||
          !std::isfinite(v))
        throw LocatedError(filename, line_no, kSampleColumns[c],
                           "'" + std::string(cell) + "' is not a finite number");
      if (c == 0) {
        if (v < t_prev)
          throw LocatedError(filename, line_no, "t",
                             "time goes backwards (" + std::string(cell) + " after " +
                                 std::to_string(t_prev) + ")");
        t_prev = v;
      }
      table.data.push_back(v);
    }
    ++table.rows;
  }
  if (!have_header) throw LocatedError(filename, 0, "", "no header row");
  return table;
}

std::string write_samples_csv(const double* data, std::size_t rows) {
  std::string out = "t,acc_x,acc_y,acc_z,gyro_x,gyro_y,gyro_z\n";
  char buf[32];
  for (std::size_t r = 0; r < rows; ++r) {
    for (std::size_t c = 0; c < 7; ++c) {
      const auto res = std::to_chars(buf, buf + sizeof buf, data[r * 7 + c]);
      out.append(buf, res.ptr);
      out.push_back(c + 1 < 7 ? ',' : '\n');
    }
  }
  return out;
}

}  // namespace calstand::formats
