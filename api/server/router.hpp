#pragma once
// Router: maps one HTTP request (method, target, body) of SPEC §7 to one ApiBackend call.
// It owns no socket and no clock, so every route and every error can be tested by calling
// route() directly. Unknown paths get 404, a known path with another method 405 with `Allow`,
// a malformed body 400 located by byte or field; the backend is not called in those cases.
// A backend that throws gets 500 (logged); the daemon carries on.

#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "api/server/api_backend.hpp"

namespace calstand::http {

struct RouteRequest {
  std::string_view method;  // as sent, e.g. "GET"
  std::string_view target;  // origin form, "/v1/sessions?x=1"; the query is ignored
  std::string_view body;
  std::string_view peer = {};  // who is asking ("unix:pid=…,uid=…"), for audit lines
};

struct RouteResult {
  daemon::ApiReply reply;
  std::vector<std::pair<std::string, std::string>> headers;  // extra fields, e.g. Allow
  // Set for GET /v1/sessions/{id}/events: the connection opens an event stream for this id
  // (through Router::subscribe) instead of sending `reply`.
  std::optional<std::string> events_for;
  // Set for a route whose answer comes later (POST /v1/stand/reset: the table thread does
  // the work): the connection calls it with a handler that sends the reply, instead of
  // sending `reply`. The handler may be called once, on the io_context thread.
  std::function<void(daemon::ApiBackend::ReplyHandler)> deferred;
};

// A session id as it may appear in a path: 1..128 of [A-Za-z0-9._-], not "." or "..".
bool valid_session_id(std::string_view id);

class Router {
 public:
  explicit Router(daemon::ApiBackend& backend) : backend_(backend) {}

  RouteResult route(const RouteRequest& request);

  // ApiBackend::subscribe_events behind the same exception boundary as route().
  std::shared_ptr<void> subscribe(const std::string& id, daemon::ApiBackend::EventSink sink,
                                  daemon::ApiReply& error);

 private:
  std::optional<RouteResult> route_stand(const std::vector<std::string_view>& parts,
                                         const RouteRequest& request, std::string_view path);
  daemon::ApiBackend& backend_;
};

}  // namespace calstand::http
