#include "tools/standctl/sanitize.hpp"

#include <cstdio>

#include "common/safe_text.hpp"

namespace calstand::standctl {

nlohmann::json terminal_safe_json(const nlohmann::json& j) {
  if (j.is_string()) return terminal_safe(j.get_ref<const std::string&>());
  if (j.is_array()) {
    nlohmann::json out = nlohmann::json::array();
    for (const auto& e : j) out.push_back(terminal_safe_json(e));
    return out;
  }
  if (j.is_object()) {
    nlohmann::json out = nlohmann::json::object();
    for (const auto& [k, v] : j.items()) out[terminal_safe(k)] = terminal_safe_json(v);
    return out;
  }
  return j;
}

std::string terminal_safe_dump(const nlohmann::json& j, int indent) {
  // Invalid UTF-8 cannot come from nlohmann's parser, but a dump must never throw.
  const std::string text = j.dump(indent, ' ', false, nlohmann::json::error_handler_t::replace);
  std::string out;
  out.reserve(text.size());
  for (std::size_t i = 0; i < text.size(); ++i) {
    const auto c = static_cast<unsigned char>(text[i]);
    const auto next = i + 1 < text.size() ? static_cast<unsigned char>(text[i + 1]) : 0;
    if (c == 0xC2 && next >= 0x80 && next <= 0x9F) {  // U+0080..U+009F: only inside strings
      char esc[8];
      std::snprintf(esc, sizeof esc, "\\u%04x", static_cast<unsigned>(next));
      out += esc;
      ++i;
      continue;
    }
    out += (c == 0x7F) ? std::string("\\u007f") : std::string(1, static_cast<char>(c));
  }
  return out;
}

}  // namespace calstand::standctl
