#include "api/server/http_server.hpp"

#include <spdlog/spdlog.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <unistd.h>

#include <boost/asio.hpp>
#include <cerrno>
#include <cstring>
#include <vector>

#include "api/listen_address.hpp"
#include "api/server/connection.hpp"

namespace calstand::http {

namespace {

using tcp = net::ip::tcp;
using unix_stream = net::local::stream_protocol;

constexpr std::string_view kBusyReply =
    "HTTP/1.1 503 Service Unavailable\r\n"
    "Server: standd\r\n"
    "Content-Type: application/json\r\n"
    "Content-Length: 32\r\n"
    "Retry-After: 1\r\n"
    "Connection: close\r\n"
    "\r\n"
    "{\"error\":\"too many connections\"}";
static_assert(std::string_view("{\"error\":\"too many connections\"}").size() == 32);

std::string peer_name(tcp::socket& s) {
  beast::error_code ec;
  const auto ep = s.remote_endpoint(ec);
  if (ec) return "tcp:?";
  return "tcp:" + ep.address().to_string() + ":" + std::to_string(ep.port());
}
// The peer's credentials name a Unix-socket client in the log (which user ran standctl).
std::string peer_name(unix_stream::socket& s) {
  ucred cred{};
  socklen_t len = sizeof cred;
  if (::getsockopt(s.native_handle(), SOL_SOCKET, SO_PEERCRED, &cred, &len) != 0) return "unix";
  return "unix:pid=" + std::to_string(cred.pid) + ",uid=" + std::to_string(cred.uid);
}

// Who a connection belongs to for its share of the slots: the address on TCP (its ports are
// one client's many connections), the user on the Unix socket.
std::string peer_key(tcp::socket& s) {
  beast::error_code ec;
  const auto ep = s.remote_endpoint(ec);
  return ec ? "tcp:?" : "tcp:" + ep.address().to_string();
}
std::string peer_key(unix_stream::socket& s) {
  ucred cred{};
  socklen_t len = sizeof cred;
  if (::getsockopt(s.native_handle(), SOL_SOCKET, SO_PEERCRED, &cred, &len) != 0) return "uid:?";
  return "uid:" + std::to_string(cred.uid);
}

template <class Socket>
void refuse_busy(Socket& socket) {
  beast::error_code ignored;
  socket.non_blocking(true, ignored);
  net::write(socket, net::buffer(kBusyReply.data(), kBusyReply.size()), ignored);
  socket.shutdown(net::socket_base::shutdown_both, ignored);
  socket.close(ignored);
}

}  // namespace

struct HttpServer::Impl : std::enable_shared_from_this<HttpServer::Impl> {
  Impl(net::io_context& io_, daemon::ApiBackend& backend, std::string listen_,
       std::optional<std::string> token, HttpLimits limits)
      : io(io_),
        listen(std::move(listen_)),
        has_token(token.has_value() && !token->empty()),
        ctx(std::make_shared<ServerContext>(backend, std::move(token), limits,
                                            io_.get_executor())) {}

  net::io_context& io;
  std::string listen;
  bool has_token;
  std::shared_ptr<ServerContext> ctx;
  std::optional<tcp::acceptor> tcp_acceptor;
  std::optional<unix_stream::acceptor> unix_acceptor;
  std::string unix_path;  // the socket file we created, removed on stop
  std::string bound;
  std::optional<net::steady_timer> retry_timer;

  Result<void> start_tcp(const ListenAddress& a) {
    if (!has_token) {
      return Error{"api " + listen + ": a tcp listener needs a bearer token (daemon.token_file)"};
    }
    beast::error_code ec;
    tcp::endpoint ep;
    const auto address = net::ip::make_address(a.host, ec);
    if (!ec) {
      ep = tcp::endpoint(address, a.port);
    } else {
      tcp::resolver resolver(io);
      const auto results = resolver.resolve(a.host, std::to_string(a.port), ec);
      if (ec || results.empty())
        return Error{"api " + listen + ": cannot resolve host '" + a.host + "': " + ec.message()};
      ep = results.begin()->endpoint();
    }
    tcp::acceptor acc(io);
    if (acc.open(ep.protocol(), ec); ec)
      return Error{"api " + listen + ": socket: " + ec.message()};
    acc.set_option(net::socket_base::reuse_address(true), ec);
    if (acc.bind(ep, ec); ec) return Error{"api " + listen + ": bind: " + ec.message()};
    if (acc.listen(net::socket_base::max_listen_connections, ec); ec) {
      return Error{"api " + listen + ": listen: " + ec.message()};
    }
    const auto local = acc.local_endpoint(ec);
    ListenAddress b = a;
    b.host = local.address().to_string();
    b.port = local.port();
    bound = b.to_string();
    tcp_acceptor.emplace(std::move(acc));
    return success();
  }

  Result<void> start_unix(const ListenAddress& a) {
    const std::string& path = a.path;
    if (path.size() >= sizeof(sockaddr_un{}.sun_path)) {
      return Error{"api " + listen + ": socket path longer than " +
                   std::to_string(sizeof(sockaddr_un{}.sun_path) - 1) + " bytes"};
    }
    beast::error_code ec;
    struct stat st {};
    if (::lstat(path.c_str(), &st) == 0) {
      if (!S_ISSOCK(st.st_mode))
        return Error{"api " + listen + ": " + path + " exists and is not a socket"};
      // A socket file: in use if someone accepts on it, otherwise left behind by a dead daemon.
      unix_stream::socket probe(io);
      probe.connect(unix_stream::endpoint(path), ec);
      if (!ec) return Error{"api " + listen + ": another process is listening on " + path};
      if (::unlink(path.c_str()) != 0) {
        return Error{"api " + listen + ": cannot remove stale socket " + path + ": " +
                     std::strerror(errno)};
      }
      spdlog::info("http: removed stale socket {}", path);
    }
    unix_stream::acceptor acc(io);
    if (acc.open(unix_stream(), ec); ec)
      return Error{"api " + listen + ": socket: " + ec.message()};
    // The file is created by bind with the process umask; narrow it so that there is no
    // moment in which the socket is wider than 0660, then set 0660 exactly.
    const mode_t old_mask = ::umask(0117);
    acc.bind(unix_stream::endpoint(path), ec);
    ::umask(old_mask);
    if (ec) return Error{"api " + listen + ": bind: " + ec.message()};
    unix_path = path;
    if (::chmod(path.c_str(), 0660) != 0) {
      return Error{"api " + listen + ": chmod 0660: " + std::strerror(errno)};
    }
    if (acc.listen(net::socket_base::max_listen_connections, ec); ec) {
      return Error{"api " + listen + ": listen: " + ec.message()};
    }
    bound = a.to_string();
    unix_acceptor.emplace(std::move(acc));
    return success();
  }

  template <class Acceptor>
  void accept(Acceptor& acceptor) {
    acceptor.async_accept(
        [self = shared_from_this(), &acceptor](beast::error_code ec,
                                               typename Acceptor::protocol_type::socket socket) {
          self->on_accept(acceptor, ec, std::move(socket));
        });
  }

  template <class Acceptor, class Socket>
  void on_accept(Acceptor& acceptor, beast::error_code ec, Socket socket) {
    if (ctx->stopping || ec == net::error::operation_aborted) return;
    if (ec) {
      // Out of descriptors and the like: log, wait a little, accept again (no busy loop).
      spdlog::warn("http: accept failed: {}", ec.message());
      retry_timer.emplace(io);
      retry_timer->expires_after(std::chrono::milliseconds(100));
      retry_timer->async_wait([self = shared_from_this(), &acceptor](beast::error_code e) {
        if (!e && !self->ctx->stopping) self->accept(acceptor);
      });
      return;
    }
    std::string peer = peer_name(socket);
    const std::string key = peer_key(socket);
    const auto decision = ctx->slots.admit(key);
    if (decision.verdict == ConnectionSlots::Verdict::refuse) {
      ctx->refusals.refused("503 no free connection",
                            "http: " + peer +
                                ": no connection could give its slot up (each is answering a "
                                "request or streaming events); refused with 503");
      refuse_busy(socket);
      return accept(acceptor);
    }
    if (decision.verdict == ConnectionSlots::Verdict::evict) evict(decision.evict_id, peer);
    using Protocol = typename Acceptor::protocol_type;
    const auto id = ctx->next_id++;
    auto conn = std::make_shared<Connection<Protocol>>(std::move(socket), ctx, id, std::move(peer));
    ctx->connections.emplace(id, conn);
    ctx->slots.add(id, key);
    conn->start();
    accept(acceptor);
  }

  // The oldest connection still waiting for a request gives its slot to a newcomer.
  void evict(std::uint64_t id, const std::string& newcomer) {
    const auto it = ctx->connections.find(id);
    const auto victim = it == ctx->connections.end() ? nullptr : it->second.lock();
    if (victim) {
      victim->evict();
    } else {
      ctx->slots.remove(id);
    }
    ctx->refusals.refused("idle connection closed for a newcomer",
                          "http: " + newcomer + ": slots full, closed the oldest idle connection");
  }

  void stop() {
    ctx->stopping = true;
    ctx->refusals.flush();
    beast::error_code ec;
    if (retry_timer) retry_timer->cancel();
    if (tcp_acceptor) tcp_acceptor->close(ec);
    if (unix_acceptor) unix_acceptor->close(ec);
    std::vector<std::shared_ptr<ConnectionBase>> open;
    for (auto& [id, weak] : ctx->connections) {
      if (auto c = weak.lock()) open.push_back(std::move(c));
    }
    for (auto& c : open) c->close();
    ctx->connections.clear();
    if (!unix_path.empty()) {
      ::unlink(unix_path.c_str());
      unix_path.clear();
    }
  }
};

HttpServer::HttpServer(boost::asio::io_context& io, daemon::ApiBackend& backend,
                       const std::string& listen, std::optional<std::string> bearer_token,
                       HttpLimits limits)
    : impl_(std::make_shared<Impl>(io, backend, listen, std::move(bearer_token), limits)) {}

HttpServer::~HttpServer() { stop(); }

Result<void> HttpServer::start() {
  auto address = parse_listen_address(impl_->listen);
  if (!address) return address.error();
  if (impl_->tcp_acceptor || impl_->unix_acceptor)
    return Error{"api " + impl_->listen + ": already started"};
  impl_->ctx->stopping = false;
  if (address->kind == ListenAddress::Kind::tcp) {
    if (auto r = impl_->start_tcp(*address); !r) return r;
    impl_->accept(*impl_->tcp_acceptor);
  } else {
    if (auto r = impl_->start_unix(*address); !r) return r;
    impl_->accept(*impl_->unix_acceptor);
  }
  spdlog::info("http: API listening on {}{}", impl_->bound,
               impl_->has_token ? " (bearer token required)" : "");
  return success();
}

void HttpServer::serve_static(std::shared_ptr<const StaticFiles> files) {
  impl_->ctx->router.serve_static(std::move(files));
}

void HttpServer::stop() {
  if (impl_) impl_->stop();
}

std::string HttpServer::endpoint() const { return impl_->bound; }

std::size_t HttpServer::connection_count() const { return impl_->ctx->connections.size(); }

}  // namespace calstand::http
