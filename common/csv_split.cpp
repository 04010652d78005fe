#include "common/csv_split.hpp"

namespace calstand {

namespace {

bool is_blank(char c) { return c == ' ' || c == '\t' || c == '\r'; }

}  // namespace

std::string_view trim_csv_blanks(std::string_view s) {
  while (!s.empty() && is_blank(s.front())) s.remove_prefix(1);
  while (!s.empty() && is_blank(s.back())) s.remove_suffix(1);
  return s;
}

void split_csv_line(std::string_view line, std::vector<std::string_view>& cells) {
  cells.clear();
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = line.find(',', start);
    if (comma == std::string_view::npos) {
      cells.push_back(trim_csv_blanks(line.substr(start)));
      return;
    }
    cells.push_back(trim_csv_blanks(line.substr(start, comma - start)));
    start = comma + 1;
  }
}

}  // namespace calstand
