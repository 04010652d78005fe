#include "api/server/router.hpp"

#include <spdlog/spdlog.h>

#include <array>
#include <exception>
#include <memory>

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

RouteResult reply(ApiReply r) { return RouteResult{std::move(r), {}, std::nullopt, {}}; }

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

}  // namespace

// /v1/health, /v1/health/live, /v1/stand and /v1/stand/reset; nullopt: no such route.
std::optional<RouteResult> Router::route_stand(const std::vector<std::string_view>& parts,
                                               const RouteRequest& request, std::string_view path) {
  const std::string_view m = request.method;
  const bool get = m == "GET";
  if (parts.size() == 2 && parts[1] == "health") {
    if (!get) return method_not_allowed(m, path, "GET");
    return reply(guarded("health", [&] { return backend_.health(); }));
  }
  // Liveness: the event loop answers. Readiness (is the stand fit to run) is /v1/health.
  if (parts.size() == 3 && parts[1] == "health" && parts[2] == "live") {
    if (!get) return method_not_allowed(m, path, "GET");
    return reply(ApiReply::json(200, {{"status", "alive"}}));
  }
  if (parts.size() == 2 && parts[1] == "stand") {
    if (!get) return method_not_allowed(m, path, "GET");
    return reply(guarded("stand", [&] { return backend_.stand(); }));
  }
  if (parts.size() == 3 && parts[1] == "stand" && parts[2] == "reset") {
    if (m != "POST") return method_not_allowed(m, path, "POST");
    RouteResult r;
    auto& backend = backend_;
    r.deferred = [&backend,
                  who = std::string(request.peer)](daemon::ApiBackend::ReplyHandler done) {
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
  return std::nullopt;
}

RouteResult Router::route(const RouteRequest& request) {
  std::string_view path = request.target.substr(0, request.target.find_first_of("?#"));
  if (!path.starts_with("/"))
    return reply(ApiReply::error(400, "request target must be an absolute path"));
  const auto parts = split_path(path);
  const std::string_view m = request.method;
  const bool get = m == "GET";
  const bool post = m == "POST";

  if (parts.size() == 1 && parts[0] == "metrics") {
    if (!get) return method_not_allowed(m, path, "GET");
    return reply(guarded("metrics", [&] { return backend_.metrics(); }));
  }
  if (parts.size() < 2 || parts[0] != "v1") return not_found(path);

  if (parts[1] == "health" || parts[1] == "stand") {
    if (auto r = route_stand(parts, request, path)) return std::move(*r);
    return not_found(path);
  }
  if (parts[1] != "sessions") return not_found(path);

  if (parts.size() == 2) {
    if (get) return reply(guarded("list_sessions", [&] { return backend_.list_sessions(); }));
    if (!post) return method_not_allowed(m, path, "GET, POST");
    auto parsed = parse_json_object(request.body);
    if (auto* err = std::get_if<JsonBodyError>(&parsed))
      return reply(ApiReply::json(400, err->to_json()));
    const auto& body = std::get<nlohmann::json>(parsed);
    if (auto err = check_session_request(body)) return reply(ApiReply::json(400, err->to_json()));
    return reply(guarded("create_session", [&] { return backend_.create_session(body); }));
  }
  if (parts.size() > 5 || (parts.size() == 5 && parts[3] != "samples")) return not_found(path);
  if (!valid_session_id(parts[2])) {
    return reply(ApiReply::error(
        400, "invalid session id '" + printable(parts[2], 64) + "' (1..128 of A-Z a-z 0-9 . _ -)"));
  }
  const std::string id(parts[2]);

  if (parts.size() == 3) {
    if (!get) return method_not_allowed(m, path, "GET");
    return reply(guarded("get_session", [&] { return backend_.get_session(id); }));
  }
  if (parts.size() == 5) {  // …/samples/{n}.npy, n decimal (3 or 003)
    if (!get) return method_not_allowed(m, path, "GET");
    const std::string_view f = parts[4];
    if (f.size() < 5 || f.size() > 10 || !f.ends_with(".npy")) return not_found(path);
    int n = 0;
    for (const char ch : f.substr(0, f.size() - 4)) {
      if (ch < '0' || ch > '9') return not_found(path);
      n = n * 10 + (ch - '0');
    }
    return reply(guarded("samples_npy", [&] { return backend_.samples_npy(id, n); }));
  }
  const std::string_view leaf = parts[3];
  static constexpr std::array<std::string_view, 3> kActions{"abort", "resume", "confirm"};
  for (const auto action : kActions) {
    if (leaf != action) continue;
    if (!post) return method_not_allowed(m, path, "POST");
    return reply(guarded(action, [&] { return backend_.session_action(id, action); }));
  }
  if (leaf == "events") {
    if (!get) return method_not_allowed(m, path, "GET");
    RouteResult r;
    r.events_for = id;
    return r;
  }
  if (leaf == "result") {
    if (!get) return method_not_allowed(m, path, "GET");
    return reply(guarded("result", [&] { return backend_.result(id); }));
  }
  if (leaf == "positions.csv") {
    if (!get) return method_not_allowed(m, path, "GET");
    return reply(guarded("positions_csv", [&] { return backend_.positions_csv(id); }));
  }
  return not_found(path);
}

std::shared_ptr<void> Router::subscribe(const std::string& id, daemon::ApiBackend::EventSink sink,
                                        ApiReply& error) {
  try {
    return backend_.subscribe_events(id, std::move(sink), error);
  } catch (const std::exception& e) {
    spdlog::error("http: backend subscribe_events threw: {}", e.what());
    error = ApiReply::error(500, std::string("internal error in subscribe_events: ") + e.what());
  } catch (...) {
    error = ApiReply::error(500, "internal error in subscribe_events");
  }
  return nullptr;
}

}  // namespace calstand::http
