#pragma once
// ApiClient: the client side of standd's HTTP API (docs/api.md) for standctl and the tests.
// One connection per call over "unix:PATH" or "tcp:HOST:PORT" (listen_address.hpp), the
// bearer token sent when given, every operation under a deadline so a dead daemon can not
// hang the CLI. Failures to connect or to read come back as Error; an HTTP error status is a
// normal ApiResponse (the caller decides what 404 means).

#include <chrono>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "api/listen_address.hpp"
#include "api/sse.hpp"
#include "common/result.hpp"

namespace calstand::standctl {

struct ApiResponse {
  int status = 0;
  std::string content_type;
  std::string body;
  std::string www_authenticate;
  std::string allow;
};

class ApiClient {
 public:
  static Result<ApiClient> create(const std::string& address, std::optional<std::string> token,
                                  std::chrono::milliseconds timeout = std::chrono::seconds(30));

  // method "GET"/"POST"/…; body sent with Content-Type application/json when present.
  Result<ApiResponse> request(std::string_view method, std::string_view target,
                              const std::optional<std::string>& body = std::nullopt) const;

  // How one connection of an event stream ended.
  enum class StreamEnd {
    stopped,      // on_event returned false (the caller has what it waited for)
    closed,       // the server closed the stream (it does after "end"; or it went away)
    interrupted,  // poll() returned true
    replied,      // a reply other than 200: `response` holds it
    lost,         // the stream had begun, then failed or fell silent: `error` says how
  };
  struct StreamOutcome {
    StreamEnd end = StreamEnd::closed;
    ApiResponse response;       // status and header fields (and the body of a non-200 reply)
    std::string last_event_id;  // the id of the last event received ("" none)
    std::string error;          // with `lost`
  };

  // GET an event stream, `Last-Event-ID: last_event_id` sent when not empty, and call
  // on_event for each event as soon as its bytes arrive, until the stream ends or on_event
  // returns false. `poll` (optional) is called at least every 200 ms while waiting (the
  // caller reads stdin, looks at a signal flag there); its true ends the call. A stream silent
  // (no byte, not even the 15 s keepalive comment) for longer than idle_timeout, or whose
  // connection fails, ends `lost`; failures before the stream began (connect, the reply's
  // header) are an Error.
  Result<StreamOutcome> stream_events(
      std::string_view target, const std::function<bool(const http::SseEvent&)>& on_event,
      std::chrono::milliseconds idle_timeout = std::chrono::seconds(50),
      const std::string& last_event_id = {}, const std::function<bool()>& poll = {}) const;

  const std::string& address() const { return text_; }

 private:
  ApiClient(http::ListenAddress a, std::string text, std::optional<std::string> token,
            std::chrono::milliseconds timeout)
      : address_(std::move(a)),
        text_(std::move(text)),
        token_(std::move(token)),
        timeout_(timeout) {}
  http::ListenAddress address_;
  std::string text_;
  std::optional<std::string> token_;
  std::chrono::milliseconds timeout_;
};

}  // namespace calstand::standctl
