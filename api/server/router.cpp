#include "api/server/router.hpp"

#include <spdlog/spdlog.h>

#include <array>
#include <exception>
#include <memory>

#include "api/openapi_document.hpp"
#include "api/server/json_body.hpp"
#include "api/server/printable.hpp"

namespace calstand::http {

using daemon::ApiReply;

bool valid_session_id(std::string_view id) {
  if (id.empty() || id.size() > 128 || id == "." || id == "..") return false;
  for (const char c : id) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '.' || c == '_' || c == '-';
    if (!ok) return false;
  }
  return true;
}

namespace {

std::vector<std::string_view> split_path(std::string_view path) {
  std::vector<std::string_view> parts;
  path.remove_prefix(1);  // leading '/'
  while (true) {
    const auto slash = path.find('/');
    parts.push_back(path.substr(0, slash));
    if (slash == std::string_view::npos) break;
    path.remove_prefix(slash + 1);
  }
  return parts;
}

RouteResult reply(ApiReply r) {
  return RouteResult{std::move(r), {}, std::nullopt, std::nullopt, {}};
}

RouteResult not_found(std::string_view path) {
  return reply(ApiReply::error(404, "no route " + printable(path)));
}

RouteResult method_not_allowed(std::string_view method, std::string_view path, std::string allow) {
  RouteResult r =
      reply(ApiReply::error(405, "method " + printable(method, 32) + " not allowed on " +
                                     printable(path) + " (allowed: " + allow + ")"));
  r.headers.emplace_back("Allow", std::move(allow));
  return r;
}

// Calls the backend, turning an exception into 500 so that one bad request can not end the
// daemon. The backend's own 4xx/5xx replies pass through untouched (409, 422, …).
template <typename F>
ApiReply guarded(std::string_view what, F&& call) {
  try {
    return call();
  } catch (const std::exception& e) {
    spdlog::error("http: backend {} threw: {}", what, e.what());
    return ApiReply::error(500, "internal error in " + std::string(what) + ": " + e.what());
  } catch (...) {
    spdlog::error("http: backend {} threw a non-standard exception", what);
    return ApiReply::error(500, "internal error in " + std::string(what));
  }
}

// One path segment against one template segment: a literal, "{name}" (any segment) or
// "{name}.ext" (1..6 decimal digits, then the extension). Captures go to `params`.
bool match_segment(std::string_view pattern, std::string_view segment, RouteParams& params) {
  if (!pattern.starts_with('{')) return pattern == segment;
  const auto close = pattern.find('}');
  const std::string_view suffix = pattern.substr(close + 1);
  if (suffix.empty()) {
    params.push_back(segment);
    return true;
  }
  if (!segment.ends_with(suffix)) return false;
  const std::string_view digits = segment.substr(0, segment.size() - suffix.size());
  if (digits.empty() || digits.size() > 6) return false;
  for (const char c : digits) {
    if (c < '0' || c > '9') return false;
  }
  params.push_back(digits);
  return true;
}

bool match_path(std::string_view pattern, const std::vector<std::string_view>& parts,
                RouteParams& params) {
  const auto want = split_path(pattern);
  if (want.size() != parts.size()) return false;
  params.clear();
  for (std::size_t i = 0; i < want.size(); ++i) {
    if (!match_segment(want[i], parts[i], params)) return false;
  }
  return true;
}

int decimal(std::string_view digits) {
  int n = 0;
  for (const char c : digits) n = n * 10 + (c - '0');
  return n;
}

}  // namespace

// The route table: every route standd serves, with its path in OpenAPI template form (the
// OpenAPI test walks this table). Order matters only where two templates could both match.
const std::vector<Router::Route>& Router::table() {
  static const std::vector<Route> routes{
      {"GET", "/metrics", &Router::get_metrics},
      {"GET", "/v1/health", &Router::get_health},
      {"GET", "/v1/health/live", &Router::get_live},
      {"GET", "/v1/stand", &Router::get_stand},
      {"POST", "/v1/stand/reset", &Router::post_stand_reset},
      {"GET", "/v1/plans", &Router::get_plans},
      {"GET", "/v1/plans/{name}", &Router::get_plan},
      {"GET", "/v1/sessions", &Router::get_sessions},
      {"POST", "/v1/sessions", &Router::post_sessions},
      {"GET", "/v1/sessions/{id}", &Router::get_session},
      {"POST", "/v1/sessions/{id}/abort", &Router::post_action},
      {"POST", "/v1/sessions/{id}/resume", &Router::post_action},
      {"POST", "/v1/sessions/{id}/confirm", &Router::post_action},
      {"GET", "/v1/sessions/{id}/events", &Router::get_events},
      {"GET", "/v1/sessions/{id}/result", &Router::get_result},
      {"GET", "/v1/sessions/{id}/positions.csv", &Router::get_positions_csv},
      {"GET", "/v1/sessions/{id}/samples/{n}.npy", &Router::get_samples_npy},
      {"GET", "/v1/openapi.json", &Router::get_openapi},
      // The dashboard (docs/dashboard.md); its other files are the fallback in route().
      {"GET", "/", &Router::get_static},
  };
  return routes;
}

std::vector<RouteSpec> Router::routes() {
  std::vector<RouteSpec> out;
  for (const auto& r : table()) out.push_back({r.method, r.path});
  return out;
}

RouteResult Router::route(const RouteRequest& request) {
  const std::string_view path = request.target.substr(0, request.target.find_first_of("?#"));
  if (!path.starts_with("/"))
    return reply(ApiReply::error(400, "request target must be an absolute path"));
  const auto parts = split_path(path);
  // A malformed id is named as such whatever follows it (and never reaches a file name).
  if (parts.size() >= 3 && parts[0] == "v1" && parts[1] == "sessions" &&
      !valid_session_id(parts[2])) {
    return reply(ApiReply::error(
        400, "invalid session id '" + printable(parts[2], 64) + "' (1..128 of A-Z a-z 0-9 . _ -)"));
  }
  std::string allow;
  RouteParams params;
  for (const auto& r : table()) {
    if (!match_path(r.path, parts, params)) continue;
    if (r.method == request.method) return (this->*r.handle)(request, params);
    if (allow.find(r.method) != std::string::npos) continue;
    if (!allow.empty()) allow += ", ";
    allow += r.method;
  }
  if (!allow.empty()) return method_not_allowed(request.method, path, std::move(allow));
  if (StaticFiles::is_static_path(path)) {
    if (request.method == "GET") return get_static(request, params);
    return method_not_allowed(request.method, path, "GET");
  }
  return not_found(path);
}

RouteResult Router::get_metrics(const RouteRequest&, const RouteParams&) {
  return reply(guarded("metrics", [&] { return backend_.metrics(); }));
}

RouteResult Router::get_health(const RouteRequest&, const RouteParams&) {
  return reply(guarded("health", [&] { return backend_.health(); }));
}

// Liveness: the event loop answers. Readiness (is the stand fit to run) is /v1/health.
RouteResult Router::get_live(const RouteRequest&, const RouteParams&) {
  return reply(ApiReply::json(200, {{"status", "alive"}}));
}

RouteResult Router::get_stand(const RouteRequest&, const RouteParams&) {
  return reply(guarded("stand", [&] { return backend_.stand(); }));
}

RouteResult Router::post_stand_reset(const RouteRequest& request, const RouteParams&) {
  RouteResult r;
  auto& backend = backend_;
  r.deferred = [&backend, who = std::string(request.peer)](daemon::ApiBackend::ReplyHandler done) {
    // The handler is called once, whether the backend answers or throws.
    auto pending = std::make_shared<daemon::ApiBackend::ReplyHandler>(std::move(done));
    auto answer = [pending](ApiReply reply) {
      if (!*pending) return;
      auto handler = std::move(*pending);
      *pending = nullptr;
      handler(std::move(reply));
    };
    try {
      backend.stand_reset(who, answer);
    } catch (const std::exception& e) {
      spdlog::error("http: backend stand_reset threw: {}", e.what());
      answer(ApiReply::error(500, std::string("internal error in stand_reset: ") + e.what()));
    }
  };
  return r;
}

RouteResult Router::get_plans(const RouteRequest&, const RouteParams&) {
  return reply(guarded("list_plans", [&] { return backend_.list_plans(); }));
}

RouteResult Router::get_plan(const RouteRequest&, const RouteParams& params) {
  // Plan names are file stems in plans_dirs: the session id's alphabet keeps paths out.
  if (!valid_session_id(params[0])) {
    return reply(ApiReply::error(
        400, "invalid plan name '" + printable(params[0], 64) + "' (1..128 of A-Z a-z 0-9 . _ -)"));
  }
  return reply(guarded("get_plan", [&] { return backend_.get_plan(std::string(params[0])); }));
}

RouteResult Router::get_sessions(const RouteRequest&, const RouteParams&) {
  return reply(guarded("list_sessions", [&] { return backend_.list_sessions(); }));
}

RouteResult Router::post_sessions(const RouteRequest& request, const RouteParams&) {
  auto parsed = parse_json_object(request.body);
  if (auto* err = std::get_if<JsonBodyError>(&parsed))
    return reply(ApiReply::json(400, err->to_json()));
  const auto& body = std::get<nlohmann::json>(parsed);
  if (auto err = check_session_request(body)) return reply(ApiReply::json(400, err->to_json()));
  return reply(guarded("create_session", [&] { return backend_.create_session(body); }));
}

RouteResult Router::get_session(const RouteRequest&, const RouteParams& params) {
  return reply(
      guarded("get_session", [&] { return backend_.get_session(std::string(params[0])); }));
}

RouteResult Router::post_action(const RouteRequest& request, const RouteParams& params) {
  const std::string_view path = request.target.substr(0, request.target.find_first_of("?#"));
  const std::string_view action = path.substr(path.rfind('/') + 1);
  return reply(
      guarded(action, [&] { return backend_.session_action(std::string(params[0]), action); }));
}

namespace {

// Last-Event-ID: the decimal id of an event this daemon sent (sse.hpp). Anything else (empty,
// not a number, out of range) is as if absent: the stream starts with the current state, which
// is what a client that cannot be replayed to needs anyway.
std::optional<std::uint64_t> event_id(std::string_view text) {
  while (!text.empty() && (text.front() == ' ' || text.front() == '\t')) text.remove_prefix(1);
  while (!text.empty() && (text.back() == ' ' || text.back() == '\t')) text.remove_suffix(1);
  if (text.empty() || text.size() > 19) return std::nullopt;
  std::uint64_t n = 0;
  for (const char c : text) {
    if (c < '0' || c > '9') return std::nullopt;
    n = n * 10 + static_cast<std::uint64_t>(c - '0');
  }
  return n;
}

}  // namespace

RouteResult Router::get_events(const RouteRequest& request, const RouteParams& params) {
  RouteResult r;
  r.events_for = std::string(params[0]);
  r.events_after = event_id(request.last_event_id);
  return r;
}

RouteResult Router::get_result(const RouteRequest&, const RouteParams& params) {
  return reply(guarded("result", [&] { return backend_.result(std::string(params[0])); }));
}

RouteResult Router::get_positions_csv(const RouteRequest&, const RouteParams& params) {
  return reply(
      guarded("positions_csv", [&] { return backend_.positions_csv(std::string(params[0])); }));
}

// …/samples/{n}.npy, n decimal (3 or 003).
RouteResult Router::get_samples_npy(const RouteRequest&, const RouteParams& params) {
  return reply(guarded("samples_npy", [&] {
    return backend_.samples_npy(std::string(params[0]), decimal(params[1]));
  }));
}

// The API description built from docs/openapi.yaml. On TCP it needs the token like every route
// but the health probes (auth.cpp): without it a client learns nothing of the route table.
RouteResult Router::get_openapi(const RouteRequest&, const RouteParams&) {
  return reply(ApiReply{200, "application/json", std::string(api::openapi_json())});
}

RouteResult Router::get_static(const RouteRequest& request, const RouteParams&) {
  const std::string_view path = request.target.substr(0, request.target.find_first_of("?#"));
  if (!static_) return reply(ApiReply::error(404, "no dashboard on this server"));
  StaticReply r = static_->serve(path, request.if_none_match);
  return RouteResult{std::move(r.reply), std::move(r.headers), std::nullopt, std::nullopt, {}};
}

std::shared_ptr<void> Router::subscribe(const std::string& id,
                                        std::optional<std::uint64_t> after_id,
                                        daemon::ApiBackend::EventSink sink, ApiReply& error) {
  try {
    return backend_.subscribe_events(id, after_id, std::move(sink), error);
  } catch (const std::exception& e) {
    spdlog::error("http: backend subscribe_events threw: {}", e.what());
    error = ApiReply::error(500, std::string("internal error in subscribe_events: ") + e.what());
  } catch (...) {
    error = ApiReply::error(500, "internal error in subscribe_events");
  }
  return nullptr;
}

}  // namespace calstand::http
