#include "tools/standctl/api_client.hpp"

#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>

#include "tools/standctl/event_stream_decoder.hpp"

namespace calstand::standctl {

namespace net = boost::asio;
namespace beast = boost::beast;
namespace bhttp = boost::beast::http;

namespace {

// Runs one asynchronous operation to completion on `io` and returns its error code; the
// asynchronous form is what lets basic_stream enforce its deadline.
template <typename Start>
beast::error_code run(net::io_context& io, Start&& start) {
  beast::error_code result = net::error::would_block;
  start([&result](beast::error_code ec, auto&&...) { result = ec; });
  io.restart();
  io.run();
  return result;
}

std::string describe(std::string_view what, const std::string& address,
                     const beast::error_code& ec) {
  if (ec == beast::error::timeout) return std::string(what) + " " + address + ": timed out";
  return std::string(what) + " " + address + ": " + ec.message();
}

template <class Protocol>
Result<void> connect(net::io_context& io, beast::basic_stream<Protocol>& stream,
                     const http::ListenAddress& a, const std::string& text,
                     std::chrono::milliseconds timeout) {
  stream.expires_after(timeout);
  beast::error_code ec;
  if constexpr (std::is_same_v<Protocol, net::ip::tcp>) {
    net::ip::tcp::resolver resolver(io);
    const auto endpoints = resolver.resolve(a.host, std::to_string(a.port), ec);
    if (ec) return Error{describe("cannot resolve", text, ec)};
    ec = run(io, [&](auto h) {
      stream.async_connect(endpoints, [h](beast::error_code e, auto) mutable { h(e); });
    });
  } else {
    ec = run(io, [&](auto h) { stream.async_connect(typename Protocol::endpoint(a.path), h); });
  }
  if (ec) return Error{describe("cannot connect to standd at", text, ec)};
  return success();
}

ApiResponse to_response(const bhttp::response_header<>& h) {
  ApiResponse r;
  r.status = static_cast<int>(h.result_int());
  r.content_type = std::string(h[bhttp::field::content_type]);
  r.www_authenticate = std::string(h[bhttp::field::www_authenticate]);
  r.allow = std::string(h[bhttp::field::allow]);
  return r;
}

bhttp::request<bhttp::string_body> make_request(std::string_view method, std::string_view target,
                                                const std::optional<std::string>& body,
                                                const std::optional<std::string>& token,
                                                const http::ListenAddress& a) {
  bhttp::request<bhttp::string_body> req;
  req.method_string(method);
  req.target(target);
  req.version(11);
  req.set(bhttp::field::host, a.kind == http::ListenAddress::Kind::tcp ? a.host : "localhost");
  req.set(bhttp::field::user_agent, "standctl");
  req.set(bhttp::field::accept, "application/json, text/event-stream, text/csv, text/plain");
  if (token) req.set(bhttp::field::authorization, "Bearer " + *token);
  if (body) {
    req.set(bhttp::field::content_type, "application/json");
    req.body() = *body;
  }
  req.keep_alive(false);
  req.prepare_payload();
  return req;
}

template <class Protocol>
Result<ApiResponse> do_request(const http::ListenAddress& a, const std::string& text,
                               const std::optional<std::string>& token,
                               std::chrono::milliseconds timeout, std::string_view method,
                               std::string_view target, const std::optional<std::string>& body) {
  net::io_context io;
  beast::basic_stream<Protocol> stream(io);
  if (auto r = connect(io, stream, a, text, timeout); !r) return r.error();
  auto req = make_request(method, target, body, token, a);
  stream.expires_after(timeout);
  if (auto ec = run(io, [&](auto h) { bhttp::async_write(stream, req, h); })) {
    return Error{describe("sending to", text, ec)};
  }
  beast::flat_buffer buffer;
  bhttp::response_parser<bhttp::string_body> parser;
  parser.body_limit(256 * 1024 * 1024);  // results and CSVs of long sessions are large
  stream.expires_after(timeout);
  if (auto ec = run(io, [&](auto h) { bhttp::async_read(stream, buffer, parser, h); })) {
    return Error{describe("reading the reply of", text, ec)};
  }
  ApiResponse r = to_response(parser.get().base());
  r.body = std::move(parser.get().body());
  return r;
}

// Reads one chunk of what the socket has (at least a byte), giving poll() a turn every 200 ms;
// the stream's own deadline is not used (it would close the socket): idle time is counted here.
template <class Stream>
beast::error_code read_some(net::io_context& io, Stream& stream, std::array<char, 4096>& buf,
                            std::size_t& n, bool& interrupted, const std::function<bool()>& poll,
                            std::chrono::steady_clock::time_point give_up) {
  bool done = false;
  beast::error_code result;
  stream.async_read_some(net::buffer(buf), [&](beast::error_code ec, std::size_t got) {
    result = ec;
    n = got;
    done = true;
  });
  io.restart();
  while (!done) {
    io.run_for(std::chrono::milliseconds(200));
    if (done) break;
    interrupted = poll && poll();
    if (interrupted || std::chrono::steady_clock::now() > give_up) {
      stream.socket().cancel();
      io.restart();
      io.run();  // the cancelled read's handler
      return interrupted ? beast::error_code{} : beast::error_code(beast::error::timeout);
    }
  }
  return result;
}

template <class Protocol>
Result<ApiClient::StreamOutcome> do_stream(
    const http::ListenAddress& a, const std::string& text, const std::optional<std::string>& token,
    std::chrono::milliseconds timeout, std::string_view target, const std::string& last_event_id,
    const std::function<bool(const http::SseEvent&)>& on_event,
    std::chrono::milliseconds idle_timeout, const std::function<bool()>& poll) {
  using Clock = std::chrono::steady_clock;
  net::io_context io;
  beast::basic_stream<Protocol> stream(io);
  if (auto r = connect(io, stream, a, text, timeout); !r) return r.error();
  auto req = make_request("GET", target, std::nullopt, token, a);
  if (!last_event_id.empty()) req.set("Last-Event-ID", last_event_id);
  stream.expires_after(timeout);
  if (auto ec = run(io, [&](auto h) { bhttp::async_write(stream, req, h); })) {
    return Error{describe("sending to", text, ec)};
  }
  stream.expires_never();
  ApiClient::StreamOutcome out;
  out.last_event_id = last_event_id;
  EventStreamDecoder decoder;
  std::array<char, 4096> buf{};
  auto last_byte = Clock::now();
  while (true) {
    std::size_t n = 0;
    bool interrupted = false;
    const auto limit = decoder.header_done() && decoder.status() == 200 ? idle_timeout : timeout;
    const auto ec = read_some(io, stream, buf, n, interrupted, poll, last_byte + limit);
    if (interrupted) {
      out.end = ApiClient::StreamEnd::interrupted;
      return out;
    }
    // Once the stream has begun, a failure is how it ended (the caller reconnects), not an
    // error of the request.
    const bool streaming = decoder.header_done() && decoder.status() == 200;
    const auto failed = [&](const std::string& why) -> Result<ApiClient::StreamOutcome> {
      if (!streaming) return Error{why};
      out.end = ApiClient::StreamEnd::lost;
      out.error = why;
      return out;
    };
    if (ec == beast::error::timeout) {
      return failed("event stream from " + text + ": nothing received for " +
                    std::to_string(limit.count() / 1000) + " s");
    }
    if (n > 0) {
      last_byte = Clock::now();
      auto events = decoder.feed(std::string_view(buf.data(), n));
      if (!events) return failed("event stream from " + text + ": " + events.error().message);
      if (decoder.header_done() && out.response.status == 0) {
        out.response = to_response(decoder.header());
      }
      for (const auto& e : *events) {
        out.last_event_id = decoder.last_event_id();
        if (!on_event(e)) {
          out.end = ApiClient::StreamEnd::stopped;
          return out;
        }
      }
      if (decoder.header_done() && decoder.status() != 200 && decoder.finished_reply()) break;
    }
    if (ec == net::error::eof || ec == net::error::connection_reset) {
      if (!decoder.header_done()) return Error{"event stream from " + text + ": closed early"};
      break;
    }
    if (ec) return failed(describe("event stream from", text, ec));
  }
  decoder.finish();
  out.response.body = decoder.body();
  out.end =
      out.response.status == 200 ? ApiClient::StreamEnd::closed : ApiClient::StreamEnd::replied;
  return out;
}

}  // namespace

Result<ApiClient> ApiClient::create(const std::string& address, std::optional<std::string> token,
                                    std::chrono::milliseconds timeout) {
  auto a = http::parse_listen_address(address);
  if (!a) return a.error();
  return ApiClient(std::move(*a), address, std::move(token), timeout);
}

Result<ApiResponse> ApiClient::request(std::string_view method, std::string_view target,
                                       const std::optional<std::string>& body) const {
  if (address_.kind == http::ListenAddress::Kind::tcp) {
    return do_request<net::ip::tcp>(address_, text_, token_, timeout_, method, target, body);
  }
  return do_request<net::local::stream_protocol>(address_, text_, token_, timeout_, method, target,
                                                 body);
}

Result<ApiClient::StreamOutcome> ApiClient::stream_events(
    std::string_view target, const std::function<bool(const http::SseEvent&)>& on_event,
    std::chrono::milliseconds idle_timeout, const std::string& last_event_id,
    const std::function<bool()>& poll) const {
  if (address_.kind == http::ListenAddress::Kind::tcp) {
    return do_stream<net::ip::tcp>(address_, text_, token_, timeout_, target, last_event_id,
                                   on_event, idle_timeout, poll);
  }
  return do_stream<net::local::stream_protocol>(address_, text_, token_, timeout_, target,
                                                last_event_id, on_event, idle_timeout, poll);
}

}  // namespace calstand::standctl
