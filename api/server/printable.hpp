#pragma once
// printable(): client bytes made safe to echo in a JSON error message or a log line. A
// request may carry any bytes; nlohmann's dump() throws on invalid UTF-8, so an echoed
// target or parser excerpt must be reduced to printable ASCII first (others become '?'),
// and cut to a length a log can take.

#include <cstddef>
#include <string>
#include <string_view>

namespace calstand::http {

inline std::string printable(std::string_view text, std::size_t max_bytes = 200) {
  std::string out;
  const std::size_t n = text.size() < max_bytes ? text.size() : max_bytes;
  out.reserve(n + 3);
  for (std::size_t i = 0; i < n; ++i) {
    const auto c = static_cast<unsigned char>(text[i]);
    out += (c >= 0x20 && c < 0x7F) ? static_cast<char>(c) : '?';
  }
  if (text.size() > max_bytes) out += "...";
  return out;
}

}  // namespace calstand::http
