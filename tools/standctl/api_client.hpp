#pragma once
// ApiClient: the client side of standd's HTTP API (SPEC §7) for standctl and the tests.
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

  // GET an event stream and call on_event for each event in order until the stream ends
  // (the server closes after "end") or on_event returns false. A non-200 reply is returned as
  // the response; idle_timeout bounds the silence between two reads (the server sends a
  // keepalive comment every 15 s).
  Result<ApiResponse> stream_events(
      std::string_view target, const std::function<bool(const http::SseEvent&)>& on_event,
      std::chrono::milliseconds idle_timeout = std::chrono::seconds(60)) const;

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
