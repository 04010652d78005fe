#pragma once
// Server-Sent Events framing (WHATWG HTML §9.2) for GET /v1/sessions/{id}/events:
// each event is `event: <name>\ndata: <one-line JSON>\n\n`; a line starting with ':' is a
// comment, used as keepalive. The stream is the body of a 200 `text/event-stream` response
// delimited by connection close; it ends after the event named "end".
// SseParser is the client side (standctl, tests): bytes in, complete events out; it keeps
// partial lines across calls, so it can be fed whatever a socket read returns.

#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

namespace calstand::http {

inline constexpr std::string_view kSseEndEvent = "end";

// One event as it goes on the wire. Newlines in `name` are replaced by spaces (they would
// split the field); `data` is dumped on one line.
std::string format_sse_event(std::string_view name, const nlohmann::json& data);

// A comment line that keeps an idle stream alive.
std::string format_sse_keepalive();

struct SseEvent {
  std::string event = "message";
  std::string data;
};

class SseParser {
 public:
  std::vector<SseEvent> feed(std::string_view bytes);

 private:
  void line(std::string_view text, std::vector<SseEvent>& out);
  std::string partial_;
  SseEvent current_;
  bool has_data_ = false;
};

}  // namespace calstand::http
