#pragma once
// ApiBackend: what the HTTP layer (api/server/) asks of the daemon, one call per route of
// docs/api.md. The HTTP layer owns sockets, parsing, authentication, size limits and SSE framing;
// the backend owns sessions, storage and the stand. Every call is made on the io_context thread
// that runs the HTTP server and must not block on the table or the IMU.
//
// Bodies are JSON (`{"error": "…"}` on every 4xx/5xx) except positions.csv and /metrics.

#include <cstdint>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>

namespace calstand::daemon {

struct ApiReply {
  int status = 200;
  std::string content_type = "application/json";
  std::string body;

  static ApiReply json(int status, const nlohmann::json& j) {
    return {status, "application/json", j.dump()};
  }
  static ApiReply error(int status, std::string_view message) {
    return json(status, nlohmann::json{{"error", message}});
  }
};

class ApiBackend {
 public:
  virtual ~ApiBackend() = default;

  virtual ApiReply health() = 0;  // GET /v1/health
  virtual ApiReply stand() = 0;   // GET /v1/stand
  // POST /v1/sessions; through the router, `body` has passed check_session_request.
  virtual ApiReply create_session(const nlohmann::json& body) = 0;
  virtual ApiReply list_sessions() = 0;                     // GET /v1/sessions
  virtual ApiReply get_session(const std::string& id) = 0;  // GET /v1/sessions/{id}
  // POST /v1/sessions/{id}/{action}, action one of "abort", "resume", "confirm".
  virtual ApiReply session_action(const std::string& id, std::string_view action) = 0;
  virtual ApiReply result(const std::string& id) = 0;         // GET …/result
  virtual ApiReply positions_csv(const std::string& id) = 0;  // GET …/positions.csv (text/csv)
  // GET …/samples/{n}.npy: step n's raw samples (application/octet-stream, docs/formats.md NPY).
  // Not pure, so that test backends need not implement it.
  virtual ApiReply samples_npy(const std::string& id, int index) {
    (void)id;
    (void)index;
    return ApiReply::error(404, "no samples route");
  }
  // GET /v1/plans: every plan in plans_dirs, with what it can resolve on this stand; GET
  // /v1/plans/{name}: one of them with its planned angles (404 unknown). Not pure, so that
  // test backends need not implement them.
  virtual ApiReply list_plans() { return ApiReply::error(404, "no plans route"); }
  virtual ApiReply get_plan(const std::string& name) {
    (void)name;
    return ApiReply::error(404, "no plans route");
  }
  virtual ApiReply metrics() = 0;  // GET /metrics (text/plain; version=0.0.4)

  // POST /v1/stand/reset: clears latched drive faults. The table is on another thread, so
  // the reply comes later: `done` is called exactly once, on the io_context thread. `who` names
  // the client for the audit log. Not pure, so that test backends need not implement it.
  using ReplyHandler = std::function<void(ApiReply)>;
  virtual void stand_reset(const std::string& who, ReplyHandler done) {
    (void)who;
    done(ApiReply::error(404, "no reset route"));
  }

  // GET /v1/sessions/{id}/events. On success returns a subscription and calls `sink` on the
  // io_context thread: first with the session's current state, then once per state change and
  // per finished step, and with event "end" after a terminal state. Each event carries its id
  // (a per-session sequence number, stable across reconnects and restarts; docs/api.md).
  // `after_id` (the client's Last-Event-ID) asks instead for the events after that id, replayed
  // from the session's record, before the live ones. Destroying the returned handle
  // unsubscribes; `sink` returning false also unsubscribes (client gone). On failure returns
  // nullptr and sets `error` (404 unknown session).
  using EventSink =
      std::function<bool(std::uint64_t id, const std::string& event, const nlohmann::json& data)>;
  virtual std::shared_ptr<void> subscribe_events(const std::string& id,
                                                 std::optional<std::uint64_t> after_id,
                                                 EventSink sink, ApiReply& error) = 0;
};

}  // namespace calstand::daemon
