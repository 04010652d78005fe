#pragma once
// Router: maps one HTTP request (method, target, body) to one ApiBackend call through a table
// of routes (docs/api.md lists them; docs/openapi.yaml describes each).
// It owns no socket and no clock, so every route and every error can be tested by calling
// route() directly. Unknown paths get 404, a known path with another method 405 with `Allow`,
// a malformed body 400 located by byte or field; the backend is not called in those cases.
// A backend that throws gets 500 (logged); the daemon carries on.

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "api/server/api_backend.hpp"
#include "api/server/static_files.hpp"

namespace calstand::http {

struct RouteRequest {
  std::string_view method;  // as sent, e.g. "GET"
  std::string_view target;  // origin form, "/v1/sessions?x=1"; the query is ignored
  std::string_view body;
  std::string_view peer = {};           // who is asking ("unix:pid=…,uid=…"), for audit lines
  std::string_view if_none_match = {};  // the field's value, for the dashboard's files
  std::string_view last_event_id = {};  // the Last-Event-ID field of a reconnecting SSE client
};

struct RouteResult {
  daemon::ApiReply reply;
  std::vector<std::pair<std::string, std::string>> headers;  // extra fields, e.g. Allow
  // Set for GET /v1/sessions/{id}/events: the connection opens an event stream for this id
  // (through Router::subscribe) instead of sending `reply`.
  std::optional<std::string> events_for;
  // With events_for: the events after this id are wanted (a valid Last-Event-ID), else the
  // current state first.
  std::optional<std::uint64_t> events_after;
  // Set for a route whose answer comes later (POST /v1/stand/reset: the table thread does
  // the work): the connection calls it with a handler that sends the reply, instead of
  // sending `reply`. The handler may be called once, on the io_context thread.
  std::function<void(daemon::ApiBackend::ReplyHandler)> deferred;
};

// A route as the API documents it: "GET" and "/v1/sessions/{id}/events".
struct RouteSpec {
  std::string_view method;
  std::string_view path;
};

// What a route's "{…}" segments matched, in order.
using RouteParams = std::vector<std::string_view>;

// A session id as it may appear in a path: 1..128 of [A-Za-z0-9._-], not "." or "..".
bool valid_session_id(std::string_view id);

class Router {
 public:
  explicit Router(daemon::ApiBackend& backend) : backend_(backend) {}

  RouteResult route(const RouteRequest& request);

  // Every route served, in OpenAPI path-template form.
  static std::vector<RouteSpec> routes();

  // The dashboard's files for `GET /` and the static paths (StaticFiles::is_static_path);
  // without them those paths are 404.
  void serve_static(std::shared_ptr<const StaticFiles> files) { static_ = std::move(files); }

  // ApiBackend::subscribe_events behind the same exception boundary as route().
  std::shared_ptr<void> subscribe(const std::string& id, std::optional<std::uint64_t> after_id,
                                  daemon::ApiBackend::EventSink sink, daemon::ApiReply& error);

 private:
  struct Route {
    std::string_view method;
    std::string_view path;
    RouteResult (Router::*handle)(const RouteRequest&, const RouteParams&);
  };
  static const std::vector<Route>& table();

  RouteResult get_metrics(const RouteRequest& request, const RouteParams& params);
  RouteResult get_health(const RouteRequest& request, const RouteParams& params);
  RouteResult get_live(const RouteRequest& request, const RouteParams& params);
  RouteResult get_stand(const RouteRequest& request, const RouteParams& params);
  RouteResult post_stand_reset(const RouteRequest& request, const RouteParams& params);
  RouteResult get_plans(const RouteRequest& request, const RouteParams& params);
  RouteResult get_plan(const RouteRequest& request, const RouteParams& params);
  RouteResult get_sessions(const RouteRequest& request, const RouteParams& params);
  RouteResult post_sessions(const RouteRequest& request, const RouteParams& params);
  RouteResult get_session(const RouteRequest& request, const RouteParams& params);
  RouteResult post_action(const RouteRequest& request, const RouteParams& params);
  RouteResult get_events(const RouteRequest& request, const RouteParams& params);
  RouteResult get_result(const RouteRequest& request, const RouteParams& params);
  RouteResult get_positions_csv(const RouteRequest& request, const RouteParams& params);
  RouteResult get_samples_npy(const RouteRequest& request, const RouteParams& params);
  RouteResult get_openapi(const RouteRequest& request, const RouteParams& params);
  RouteResult get_static(const RouteRequest& request, const RouteParams& params);
  daemon::ApiBackend& backend_;
  std::shared_ptr<const StaticFiles> static_;
};

}  // namespace calstand::http
