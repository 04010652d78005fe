#pragma once
// Server-Sent Events framing (WHATWG HTML §9.2) for GET /v1/sessions/{id}/events:
// each event is `id: <n>\nevent: <name>\ndata: <one-line JSON>\n\n`; a line starting with ':'
// is a comment, used as keepalive. The id is the event's sequence number in its session (what
// a reconnecting client sends back as Last-Event-ID; docs/api.md). The stream is the body of a 200
// `text/event-stream` response delimited by connection close; it ends after the event named "end".
// SseParser is the client side (standctl, tests): bytes in, complete events out; it keeps
// partial lines across calls, so it can be fed whatever a socket read returns.

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

namespace calstand::http {

inline constexpr std::string_view kSseEndEvent = "end";

// One event as it goes on the wire. Newlines in `name` are replaced by spaces (they would
// split the field); `data` is dumped on one line.
std::string format_sse_event(std::uint64_t id, std::string_view name, const nlohmann::json& data);

// A comment line that keeps an idle stream alive.
std::string format_sse_keepalive();

struct SseEvent {
  std::string event = "message";
  std::string data;
  std::string id;  // the stream's last event id when this event was dispatched ("" none yet)
};

class SseParser {
 public:
  std::vector<SseEvent> feed(std::string_view bytes);
  // The last event id, as the standard defines it: set by an `id` field (one without a NUL)
  // when its event is dispatched (blank line), kept across events, what a client sends as
  // Last-Event-ID when it reconnects.
  const std::string& last_event_id() const { return last_id_; }
  // Bytes of a line not yet ended (the next feed() completes it).
  std::size_t pending_bytes() const { return partial_.size(); }

 private:
  void line(std::string_view text, std::vector<SseEvent>& out);
  std::string partial_;
  SseEvent current_;
  bool has_data_ = false;
  std::string id_buffer_;  // the id field of the event being read
  std::string last_id_;    // that of the last event dispatched
};

}  // namespace calstand::http
