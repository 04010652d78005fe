#pragma once
// HttpServer: standd's HTTP/1.1 API (docs/api.md) on the daemon's single io_context.
// Listens on "unix:PATH" (socket file mode 0660, a stale file from a dead daemon is removed,
// no token) or "tcp:HOST:PORT" (a bearer token is required; every route but /v1/health checks
// it). Requests go through the Router to the ApiBackend; limits.hpp bounds what a client may
// cost. stop() closes the acceptor and every connection so that io_context::run() can return.
//
// Usage in standd:
//   calstand::http::HttpServer server(io, backend, cfg.api, token);
//   if (auto r = server.start(); !r) { spdlog::critical("{}", r.error().message); return 1; }
//   signals.async_wait([&](auto, int) { server.stop(); ... });

#include <boost/asio/io_context.hpp>
#include <cstddef>
#include <memory>
#include <optional>
#include <string>

#include "api/server/api_backend.hpp"
#include "api/server/limits.hpp"
#include "api/server/static_files.hpp"
#include "common/result.hpp"

namespace calstand::http {

class HttpServer {
 public:
  HttpServer(boost::asio::io_context& io, daemon::ApiBackend& backend, const std::string& listen,
             std::optional<std::string> bearer_token, HttpLimits limits = {});
  ~HttpServer();
  HttpServer(const HttpServer&) = delete;
  HttpServer& operator=(const HttpServer&) = delete;

  // Binds and starts accepting. Errors (bad address, address in use, no token for tcp,
  // a non-socket file in the way) come back as values; nothing is thrown.
  Result<void> start();
  // Serves the dashboard's files (api/server/static_files.hpp) at `/` and the static paths.
  void serve_static(std::shared_ptr<const StaticFiles> files);
  // Closes the acceptor and all connections (their pending operations end with
  // operation_aborted) and removes the Unix socket file. Idempotent.
  void stop();
  // The bound address in the form of `listen`, with the real port for tcp:…:0.
  std::string endpoint() const;
  // Connections open right now (for tests and /metrics).
  std::size_t connection_count() const;

  struct Impl;

 private:
  std::shared_ptr<Impl> impl_;
};

}  // namespace calstand::http
