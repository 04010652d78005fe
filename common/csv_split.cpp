#include "common/csv_split.hpp"

#include <bit>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace calstand {

namespace {

bool is_blank(char c) { return c == ' ' || c == '\t' || c == '\r'; }

// The cell without its blanks; one compare an end for the common cell, which has none (all
// three blanks are ≤ ' '). Inlined into the split, where it runs for every cell.
inline std::string_view trimmed(std::string_view s) {
  const auto low = [](char c) { return static_cast<unsigned char>(c) <= ' '; };
  if (s.empty() || (!low(s.front()) && !low(s.back()))) return s;
  while (!s.empty() && is_blank(s.front())) s.remove_prefix(1);
  while (!s.empty() && is_blank(s.back())) s.remove_suffix(1);
  return s;
}

}  // namespace

std::string_view trim_csv_blanks(std::string_view s) { return trimmed(s); }

void split_csv_line(std::string_view line, std::vector<std::string_view>& cells) {
  cells.clear();
  std::size_t start = 0, at = 0;
  const auto cell_ends_at = [&](std::size_t comma) {
    cells.push_back(trimmed(std::string_view(line.data() + start, comma - start)));
    start = comma + 1;
  };
#if defined(__SSE2__)
  // Sixteen bytes at a time, the commas as a bit mask: a positions.csv row is ~300 bytes and
  // 25 cells, and a memchr call a cell cost more than the cells' parsing around it
  // (callgrind: 1.8 M of the 22 M instructions of a 1,000-position standcal solve).
  const __m128i comma = _mm_set1_epi8(',');
  for (; at + 16 <= line.size(); at += 16) {
    const __m128i bytes = _mm_loadu_si128(reinterpret_cast<const __m128i*>(line.data() + at));
    auto mask = static_cast<unsigned>(_mm_movemask_epi8(_mm_cmpeq_epi8(bytes, comma)));
    for (; mask != 0; mask &= mask - 1)
      cell_ends_at(at + static_cast<std::size_t>(std::countr_zero(mask)));
  }
#endif
  for (; at < line.size(); ++at)
    if (line[at] == ',') cell_ends_at(at);
  cells.push_back(trimmed(line.substr(start)));
}

}  // namespace calstand
