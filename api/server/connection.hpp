#pragma once
// Connection: one accepted socket of the API, from the first request byte to the close.
// Reads requests with Beast's parser under HttpLimits (header and body caps, a deadline for the
// headers and one for the whole request), authenticates, hands the request to the Router and
// writes the reply; keeps the connection alive when the client asks for it. It tells the
// server's ConnectionSlots whether it is waiting for a request (its slot may then go to a
// newcomer) or answering one; refusals are logged through the rate-limited RefusalLog. GET …/events
// turns the connection into a Server-Sent Events stream (sse.hpp) fed by the backend's subscription
// until event "end". Templated on the stream protocol so TCP and the Unix socket share every line;
// everything runs on the one io_context thread, so no state here is locked. Errors of the peer
// (timeouts, resets, garbage) only ever close this connection.

#include <spdlog/spdlog.h>

#include <algorithm>
#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <chrono>
#include <cstdint>
#include <deque>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <unordered_map>

#include "api/server/auth.hpp"
#include "api/server/connection_slots.hpp"
#include "api/server/limits.hpp"
#include "api/server/printable.hpp"
#include "api/server/refusal_log.hpp"
#include "api/server/router.hpp"
#include "api/sse.hpp"

namespace calstand::http {

namespace net = boost::asio;
namespace beast = boost::beast;
namespace bhttp = boost::beast::http;

class ConnectionBase {
 public:
  virtual ~ConnectionBase() = default;
  virtual void close() = 0;
  // Gives the slot to a newcomer: a canned 408 (what a server says to a connection it closes
  // for sending no request; a client that was just about to send one may retry), then close.
  virtual void evict() = 0;
};

inline constexpr std::string_view kEvictedReply =
    "HTTP/1.1 408 Request Timeout\r\n"
    "Server: standd\r\n"
    "Content-Type: application/json\r\n"
    "Content-Length: 61\r\n"
    "Connection: close\r\n"
    "\r\n"
    "{\"error\":\"no request on this connection; closed for another\"}";
static_assert(std::string_view("{\"error\":\"no request on this connection; closed for another\"}")
                  .size() == 61);

// What the server and its connections share; owned jointly so that a handler still queued
// after the server object is gone finds it alive.
struct ServerContext {
  ServerContext(daemon::ApiBackend& backend, std::optional<std::string> token, HttpLimits l,
                net::any_io_executor executor)
      : router(backend),
        auth(std::move(token)),
        limits(l),
        slots(l.max_connections, l.max_connections_per_peer),
        refusals(std::move(executor)) {}
  Router router;
  BearerAuth auth;
  HttpLimits limits;
  ConnectionSlots slots;
  RefusalLog refusals;
  std::unordered_map<std::uint64_t, std::weak_ptr<ConnectionBase>> connections;
  std::uint64_t next_id = 1;
  bool stopping = false;
};

inline constexpr std::string_view kServerName = "standd";

template <class Protocol>
class Connection final : public ConnectionBase,
                         public std::enable_shared_from_this<Connection<Protocol>> {
 public:
  using Stream = beast::basic_stream<Protocol>;

  Connection(typename Protocol::socket socket, std::shared_ptr<ServerContext> ctx, std::uint64_t id,
             std::string peer)
      : stream_(std::move(socket)),
        ctx_(std::move(ctx)),
        id_(id),
        peer_(std::move(peer)),
        keepalive_timer_(stream_.get_executor()) {}

  // Whatever path ended the last handler, the server must not count this connection.
  ~Connection() override {
    ctx_->connections.erase(id_);
    ctx_->slots.remove(id_);
  }

  void start() { do_read(); }

  void evict() override {
    if (closed_) return;
    beast::error_code ec;
    auto& socket = stream_.socket();
    socket.non_blocking(true, ec);
    net::write(socket, net::buffer(kEvictedReply.data(), kEvictedReply.size()), ec);
    socket.shutdown(Protocol::socket::shutdown_send, ec);
    // Read what the client has already sent: closing over unread bytes would send a reset,
    // which can destroy the 408 before the client reads it.
    for (std::size_t drained = 0; drained < 64 * 1024;) {
      const std::size_t n = socket.read_some(net::buffer(scratch_), ec);
      if (ec) break;
      drained += n;
    }
    close();
  }

  void close() override {
    if (closed_) return;
    closed_ = true;
    subscription_.reset();  // unsubscribes from the backend
    keepalive_timer_.cancel();
    beast::error_code ec;
    stream_.socket().shutdown(Protocol::socket::shutdown_both, ec);
    stream_.close();
    ctx_->connections.erase(id_);
    ctx_->slots.remove(id_);
  }

 private:
  const HttpLimits& limits() const { return ctx_->limits; }
  void refused(std::string_view kind, const std::string& line) {
    ctx_->refusals.refused(kind, line);
  }

  void do_read() {
    ctx_->slots.set_idle(id_);  // nothing complete to answer: the slot may go to a newcomer
    parser_.emplace();
    parser_->header_limit(static_cast<std::uint32_t>(limits().max_header_bytes));
    parser_->body_limit(limits().max_body_bytes);
    read_started_ = std::chrono::steady_clock::now();
    stream_.expires_after(std::min(limits().header_timeout, limits().request_timeout));
    bhttp::async_read_header(
        stream_, buffer_, *parser_,
        beast::bind_front_handler(&Connection::on_header, this->shared_from_this()));
  }

  void on_header(beast::error_code ec, std::size_t /*bytes*/) {
    if (closed_) return;
    if (ec) return on_read_error(ec);
    if (parser_->is_done()) return handle_request();
    stream_.expires_at(read_started_ + limits().request_timeout);
    bhttp::async_read(stream_, buffer_, *parser_,
                      beast::bind_front_handler(&Connection::on_read, this->shared_from_this()));
  }

  void on_read(beast::error_code ec, std::size_t /*bytes*/) {
    if (closed_) return;
    if (ec) return on_read_error(ec);
    handle_request();
  }

  void on_read_error(beast::error_code ec) {
    if (ec == net::error::operation_aborted) return;  // a normal cancel (stop)
    if (ec == bhttp::error::end_of_stream || ec == net::error::eof ||
        ec == net::error::connection_reset || ec == bhttp::error::partial_message) {
      return close();
    }
    if (ec == beast::error::timeout) {
      spdlog::debug("http: {} request timed out", peer_);
      return close();
    }
    keep_alive_ = false;
    if (ec == bhttp::error::body_limit) {
      refused("413 body too large", "http: " + peer_ + " request body over " +
                                        std::to_string(limits().max_body_bytes) + " bytes refused");
      return send(
          daemon::ApiReply::error(
              413, "request body over " + std::to_string(limits().max_body_bytes) + " bytes"),
          {}, /*linger=*/true);
    }
    if (ec == bhttp::error::header_limit) {
      refused("431 header too large", "http: " + peer_ + " request header over " +
                                          std::to_string(limits().max_header_bytes) +
                                          " bytes refused");
      return send(
          daemon::ApiReply::error(
              431, "request header over " + std::to_string(limits().max_header_bytes) + " bytes"),
          {}, /*linger=*/true);
    }
    if (ec.category() == bhttp::make_error_code(bhttp::error::bad_method).category()) {
      refused("400 malformed request", "http: " + peer_ + " malformed request: " + ec.message());
      return send(daemon::ApiReply::error(400, "malformed HTTP request: " + ec.message()), {},
                  /*linger=*/true);
    }
    spdlog::debug("http: {} read failed: {}", peer_, ec.message());
    close();
  }

  void handle_request() {
    ctx_->slots.set_busy(id_);  // a complete request: this slot is in use until the reply is out
    auto& req = parser_->get();
    keep_alive_ = req.keep_alive();
    const std::string_view target = req.target();
    const std::string_view path = target.substr(0, target.find_first_of("?#"));
    method_ = printable(req.method_string(), 32);
    target_ = printable(target, 256);
    if (!ctx_->auth.allows(path, req[bhttp::field::authorization])) {
      refused("401 unauthorized",
              "http: " + peer_ + " " + method_ + " " + target_ + ": missing or wrong bearer token");
      return send(
          daemon::ApiReply::error(401, "authentication required: Authorization: Bearer <token>"),
          {{"WWW-Authenticate", "Bearer realm=\"standd\""}});
    }
    // The router turns backend exceptions into 500 itself; this catch is the last line that
    // keeps any other exception (a bad_alloc, a bug) from unwinding out of io_context::run.
    RouteResult r;
    try {
      r = ctx_->router.route(RouteRequest{req.method_string(), target, req.body(), peer_,
                                          req[bhttp::field::if_none_match], req["Last-Event-ID"]});
    } catch (const std::exception& e) {
      spdlog::error("http: {} {} {}: {}", peer_, method_, target_, e.what());
      r = RouteResult{
          daemon::ApiReply::error(500, "internal error"), {}, std::nullopt, std::nullopt, {}};
    }
    if (r.events_for) return start_events(*r.events_for, r.events_after);
    if (r.deferred) {
      // The reply comes later (the backend answers within its own deadline); the handler
      // keeps the connection alive until then. No read is pending meanwhile.
      return r.deferred([self = this->shared_from_this()](daemon::ApiReply reply) {
        if (!self->closed_) self->send(std::move(reply), {});
      });
    }
    send(std::move(r.reply), std::move(r.headers));
  }

  void send(daemon::ApiReply reply, std::vector<std::pair<std::string, std::string>> headers,
            bool linger = false) {
    if (reply.status < 100 || reply.status > 599)
      reply = daemon::ApiReply::error(500, "backend gave an invalid status");
    if (reply.status >= 500) {
      refused(
          std::to_string(reply.status) + " reply",
          "http: " + peer_ + " " + method_ + " " + target_ + " -> " + std::to_string(reply.status));
    } else {
      spdlog::debug("http: {} {} {} -> {}", peer_, method_, target_, reply.status);
    }
    res_ = {};
    res_.version(11);
    res_.result(static_cast<unsigned>(reply.status));
    res_.set(bhttp::field::server, kServerName);
    res_.set(bhttp::field::content_type, reply.content_type);
    res_.set(bhttp::field::cache_control, "no-store");
    for (auto& [name, value] : headers) res_.set(name, value);
    res_.body() = std::move(reply.body);
    res_.keep_alive(keep_alive_ && !linger);
    res_.prepare_payload();
    stream_.expires_after(limits().write_timeout);
    bhttp::async_write(stream_, res_,
                       [self = this->shared_from_this(), linger](
                           beast::error_code ec, std::size_t) { self->on_write(ec, linger); });
  }

  void on_write(beast::error_code ec, bool linger) {
    if (closed_) return;
    if (ec) {
      if (ec != net::error::operation_aborted)
        spdlog::debug("http: {} write failed: {}", peer_, ec.message());
      return close();
    }
    if (linger) return linger_close();
    if (!res_.keep_alive()) return shutdown_close();
    do_read();
  }

  // After an error reply to a request whose body we did not read: half-close and drain what
  // the client still sends for a moment, so that its kernel does not turn our close into a
  // reset that destroys the reply before the client reads it (the "lingering close").
  void linger_close() {
    ctx_->slots.set_idle(id_);  // answered: only draining, the slot may go
    beast::error_code ec;
    stream_.socket().shutdown(Protocol::socket::shutdown_send, ec);
    stream_.expires_after(std::chrono::seconds(1));
    drain_left_ = 4 * limits().max_body_bytes;
    drain();
  }

  void drain() {
    stream_.async_read_some(net::buffer(scratch_),
                            [self = this->shared_from_this()](beast::error_code ec, std::size_t n) {
                              if (self->closed_) return;
                              if (ec || n >= self->drain_left_) return self->close();
                              self->drain_left_ -= n;
                              self->drain();
                            });
  }

  void shutdown_close() {
    beast::error_code ec;
    stream_.socket().shutdown(Protocol::socket::shutdown_send, ec);
    close();
  }

  // ---- Server-Sent Events ----

  void start_events(const std::string& id, std::optional<std::uint64_t> after_id) {
    bhttp::response<bhttp::empty_body> head{bhttp::status::ok, 11};
    head.set(bhttp::field::server, kServerName);
    head.set(bhttp::field::content_type, "text/event-stream");
    head.set(bhttp::field::cache_control, "no-cache");
    head.set("X-Accel-Buffering", "no");
    head.keep_alive(false);  // the stream's end is the connection's close
    std::ostringstream os;
    os << head.base();
    sse_ = true;
    enqueue(os.str());

    std::weak_ptr<Connection> weak = this->shared_from_this();
    auto sink = [weak](std::uint64_t event_id, const std::string& event,
                       const nlohmann::json& data) -> bool {
      const auto self = weak.lock();
      return self && self->on_event(event_id, event, data);
    };
    daemon::ApiReply error;
    auto subscription = ctx_->router.subscribe(id, after_id, std::move(sink), error);
    if (!subscription) {
      sse_ = false;
      sse_end_ = false;
      queue_.clear();
      queued_bytes_ = 0;
      if (error.status < 400)
        error = daemon::ApiReply::error(500, "backend gave no event subscription");
      return send(std::move(error), {});
    }
    spdlog::debug("http: {} event stream for session {} opened", peer_, id);
    subscription_ = std::move(subscription);
    sse_started_ = true;
    stream_.expires_never();
    watch_peer();
    arm_keepalive();
    flush();
  }

  // Called by the backend on this thread. Returns false to unsubscribe.
  bool on_event(std::uint64_t event_id, const std::string& event, const nlohmann::json& data) {
    if (closed_ || sse_end_) return false;
    std::string text = format_sse_event(event_id, event, data);
    if (queued_bytes_ + text.size() > limits().max_sse_queue_bytes) {
      refused("slow event reader dropped", "http: " + peer_ + " reads events too slowly, dropped");
      defer_close();
      return false;
    }
    enqueue(std::move(text));
    if (event == kSseEndEvent) sse_end_ = true;
    if (sse_started_) flush();
    return !sse_end_;
  }

  // Never close (and so unsubscribe) from inside the backend's call of the sink.
  void defer_close() {
    net::post(stream_.get_executor(), [self = this->shared_from_this()] { self->close(); });
  }

  void enqueue(std::string text) {
    queued_bytes_ += text.size();
    queue_.push_back(std::move(text));
  }

  void flush() {
    if (writing_ || queue_.empty() || closed_) return;
    writing_ = true;
    stream_.expires_after(limits().write_timeout);
    net::async_write(stream_, net::buffer(queue_.front()),
                     [self = this->shared_from_this()](beast::error_code ec, std::size_t) {
                       self->on_event_written(ec);
                     });
  }

  void on_event_written(beast::error_code ec) {
    writing_ = false;
    if (closed_) return;
    if (ec) {
      spdlog::debug("http: {} event stream write failed: {}", peer_, ec.message());
      return close();
    }
    queued_bytes_ -= queue_.front().size();
    queue_.pop_front();
    if (queue_.empty() && sse_end_) {
      spdlog::debug("http: {} event stream ended", peer_);
      return shutdown_close();
    }
    flush();
  }

  // A read kept pending on the event stream sees the client leave at once (EOF or reset)
  // instead of at the next keepalive.
  void watch_peer() {
    stream_.async_read_some(net::buffer(scratch_),
                            [self = this->shared_from_this()](beast::error_code ec, std::size_t) {
                              if (self->closed_) return;
                              if (ec) return self->close();
                              self->watch_peer();  // whatever the client sends is ignored
                            });
  }

  void arm_keepalive() {
    keepalive_timer_.expires_after(limits().sse_keepalive);
    keepalive_timer_.async_wait([self = this->shared_from_this()](beast::error_code ec) {
      if (ec || self->closed_ || self->sse_end_) return;
      if (self->queued_bytes_ + 16 <= self->limits().max_sse_queue_bytes) {
        self->enqueue(format_sse_keepalive());
        self->flush();
      }
      self->arm_keepalive();
    });
  }

  Stream stream_;
  std::shared_ptr<ServerContext> ctx_;
  std::uint64_t id_;
  std::string peer_;
  beast::flat_buffer buffer_;
  std::optional<bhttp::request_parser<bhttp::string_body>> parser_;
  std::chrono::steady_clock::time_point read_started_;
  bhttp::response<bhttp::string_body> res_;
  std::string method_;
  std::string target_;
  bool keep_alive_ = false;
  bool closed_ = false;
  std::array<char, 4096> scratch_{};
  std::size_t drain_left_ = 0;

  bool sse_ = false;
  bool sse_started_ = false;
  bool sse_end_ = false;
  bool writing_ = false;
  std::deque<std::string> queue_;
  std::size_t queued_bytes_ = 0;
  std::shared_ptr<void> subscription_;
  net::steady_timer keepalive_timer_;
};

}  // namespace calstand::http
