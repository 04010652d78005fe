#include "tools/standctl/api_client.hpp"

#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>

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

template <class Protocol>
Result<ApiResponse> do_stream(const http::ListenAddress& a, const std::string& text,
                              const std::optional<std::string>& token,
                              std::chrono::milliseconds timeout, std::string_view target,
                              const std::function<bool(const http::SseEvent&)>& on_event,
                              std::chrono::milliseconds idle_timeout) {
  net::io_context io;
  beast::basic_stream<Protocol> stream(io);
  if (auto r = connect(io, stream, a, text, timeout); !r) return r.error();
  auto req = make_request("GET", target, std::nullopt, token, a);
  stream.expires_after(timeout);
  if (auto ec = run(io, [&](auto h) { bhttp::async_write(stream, req, h); })) {
    return Error{describe("sending to", text, ec)};
  }
  beast::flat_buffer buffer;
  bhttp::response_parser<bhttp::buffer_body> parser;
  parser.body_limit(boost::none);  // a stream lasts as long as its session
  stream.expires_after(timeout);
  if (auto ec = run(io, [&](auto h) { bhttp::async_read_header(stream, buffer, parser, h); })) {
    return Error{describe("reading the reply of", text, ec)};
  }
  ApiResponse response = to_response(parser.get().base());
  std::array<char, 8192> chunk{};
  http::SseParser sse;
  const bool is_stream = response.status == 200;
  while (!parser.is_done()) {
    parser.get().body().data = chunk.data();
    parser.get().body().size = chunk.size();
    stream.expires_after(is_stream ? idle_timeout : timeout);
    auto ec = run(io, [&](auto h) { bhttp::async_read(stream, buffer, parser, h); });
    if (ec == bhttp::error::need_buffer) ec = {};
    const std::size_t n = chunk.size() - parser.get().body().size;
    if (!is_stream) {
      response.body.append(chunk.data(), n);
    } else {
      for (const auto& event : sse.feed(std::string_view(chunk.data(), n))) {
        if (!on_event(event)) return response;
      }
    }
    if (ec == bhttp::error::end_of_stream || ec == net::error::eof) break;
    if (ec) return Error{describe("event stream from", text, ec)};
  }
  return response;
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

Result<ApiResponse> ApiClient::stream_events(
    std::string_view target, const std::function<bool(const http::SseEvent&)>& on_event,
    std::chrono::milliseconds idle_timeout) const {
  if (address_.kind == http::ListenAddress::Kind::tcp) {
    return do_stream<net::ip::tcp>(address_, text_, token_, timeout_, target, on_event,
                                   idle_timeout);
  }
  return do_stream<net::local::stream_protocol>(address_, text_, token_, timeout_, target, on_event,
                                                idle_timeout);
}

}  // namespace calstand::standctl
