#include "api/sse.hpp"

namespace calstand::http {

std::string format_sse_event(std::uint64_t id, std::string_view name, const nlohmann::json& data) {
  std::string clean(name);
  for (char& c : clean) {
    if (c == '\n' || c == '\r') c = ' ';
  }
  // dump() escapes control characters inside strings, so the JSON is always one line.
  return "id: " + std::to_string(id) + "\nevent: " + clean +
         "\ndata: " + data.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) + "\n\n";
}

std::string format_sse_keepalive() { return ": keepalive\n\n"; }

std::vector<SseEvent> SseParser::feed(std::string_view bytes) {
  std::vector<SseEvent> out;
  partial_.append(bytes);
  std::size_t start = 0;
  while (true) {
    const auto nl = partial_.find('\n', start);
    if (nl == std::string::npos) break;
    std::string_view text(partial_.data() + start, nl - start);
    if (!text.empty() && text.back() == '\r') text.remove_suffix(1);
    line(text, out);
    start = nl + 1;
  }
  partial_.erase(0, start);
  return out;
}

void SseParser::line(std::string_view text, std::vector<SseEvent>& out) {
  if (text.empty()) {  // blank line: dispatch
    // The id becomes the stream's last id only now: an event cut off before its blank line
    // was not received, and a reconnect must ask for it again.
    last_id_ = id_buffer_;
    if (has_data_) {
      current_.id = last_id_;
      out.push_back(std::move(current_));
    }
    current_ = SseEvent{};
    has_data_ = false;
    return;
  }
  if (text.front() == ':') return;  // comment
  const auto colon = text.find(':');
  std::string_view field = text.substr(0, colon);
  std::string_view value =
      colon == std::string_view::npos ? std::string_view{} : text.substr(colon + 1);
  if (!value.empty() && value.front() == ' ') value.remove_prefix(1);
  if (field == "event") {
    current_.event = std::string(value);
  } else if (field == "data") {
    if (has_data_) current_.data += '\n';
    current_.data += value;
    has_data_ = true;
  } else if (field == "id") {
    // The standard ignores an id holding NUL; it stays the last id until the next one.
    if (value.find('\0') == std::string_view::npos) id_buffer_ = std::string(value);
  }
  // "retry" is not used by standd; unknown fields are ignored per the standard.
}

}  // namespace calstand::http
