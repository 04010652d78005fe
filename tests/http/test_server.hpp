#pragma once
// Test harness: a real HttpServer on a real socket (TCP 127.0.0.1:0 or a Unix socket in a
// fresh temp directory) in front of a FakeBackend, its io_context run by one thread as in
// standd; plus the clients the tests drive it with: curl as a child process and raw bytes
// over a socket (for requests no well-behaved client would send).

#include <unistd.h>

#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <future>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "api/listen_address.hpp"
#include "api/server/http_server.hpp"
#include "fake_backend.hpp"

namespace calstand::test {

inline std::filesystem::path make_temp_dir() {
  std::string templ = (std::filesystem::temp_directory_path() / "calstand-http-XXXXXX").string();
  if (!::mkdtemp(templ.data())) throw std::runtime_error("mkdtemp failed");
  return templ;
}

inline http::HttpLimits test_limits() {
  http::HttpLimits l;
  l.request_timeout = std::chrono::milliseconds(1500);
  l.write_timeout = std::chrono::milliseconds(1500);
  l.sse_keepalive = std::chrono::milliseconds(100);
  l.max_connections = 16;
  return l;
}

class TestServer {
 public:
  // listen "tcp" → tcp:127.0.0.1:0 with `token`; "unix" → a socket in a temp dir, no token.
  explicit TestServer(const std::string& kind,
                      std::optional<std::string> token = std::string("t0ken-123"),
                      http::HttpLimits limits = test_limits())
      : dir_(make_temp_dir()),
        listen_(kind == "unix" ? "unix:" + (dir_ / "api.sock").string() : "tcp:127.0.0.1:0"),
        token_(kind == "unix" ? std::nullopt : token),
        backend_(io_),
        server_(io_, backend_, listen_, token_, limits) {
    auto r = server_.start();
    if (!r) throw std::runtime_error("server did not start: " + r.error().message);
    endpoint_ = server_.endpoint();
    thread_ = std::thread([this] {
      io_.run();
      done_.set_value();
    });
  }
  ~TestServer() {
    stop();
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }

  // stop() posted to the io thread; true when io_context::run() returned within `limit`.
  bool stop(std::chrono::seconds limit = std::chrono::seconds(10)) {
    if (!thread_.joinable()) return true;
    boost::asio::post(io_, [this] { server_.stop(); });
    const bool returned = done_future_.wait_for(limit) == std::future_status::ready;
    if (!returned) io_.stop();
    thread_.join();
    return returned;
  }

  std::size_t connection_count() {
    std::promise<std::size_t> p;
    boost::asio::post(io_, [&] { p.set_value(server_.connection_count()); });
    return p.get_future().get();
  }

  const std::string& endpoint() const { return endpoint_; }
  const std::optional<std::string>& token() const { return token_; }
  FakeBackend& backend() { return backend_; }
  const std::filesystem::path& dir() const { return dir_; }

 private:
  std::filesystem::path dir_;
  std::string listen_;
  std::optional<std::string> token_;
  boost::asio::io_context io_;
  FakeBackend backend_;
  http::HttpServer server_;
  std::string endpoint_;
  std::promise<void> done_;
  std::future<void> done_future_ = done_.get_future();
  std::thread thread_;
};

inline std::string shell_quote(const std::string& s) {
  std::string out = "'";
  for (const char c : s) {
    if (c == '\'')
      out += "'\\''";
    else
      out += c;
  }
  return out + "'";
}

inline std::string read_file(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

struct CurlResult {
  int status = 0;       // HTTP status, 0 when curl got none
  std::string headers;  // raw header block(s)
  std::string body;
};

// curl as a child process against the server's endpoint; `args` go before the URL.
inline CurlResult curl(const TestServer& s, const std::string& target,
                       const std::vector<std::string>& args = {}) {
  const auto dir = s.dir();
  const auto head = dir / "curl.head";
  const auto body = dir / "curl.body";
  std::string cmd = "curl -sS --max-time 20 -D " + shell_quote(head.string()) + " -o " +
                    shell_quote(body.string()) + " -w '%{http_code}'";
  auto a = http::parse_listen_address(s.endpoint());
  std::string url;
  if (a->kind == http::ListenAddress::Kind::unix_socket) {
    cmd += " --unix-socket " + shell_quote(a->path);
    url = "http://localhost" + target;
  } else {
    url = "http://127.0.0.1:" + std::to_string(a->port) + target;
  }
  for (const auto& arg : args) cmd += " " + shell_quote(arg);
  cmd += " " + shell_quote(url) + " 2>/dev/null";
  FILE* pipe = ::popen(cmd.c_str(), "r");
  if (!pipe) throw std::runtime_error("popen curl failed");
  std::string out;
  char buf[256];
  while (const auto n = std::fread(buf, 1, sizeof buf, pipe)) out.append(buf, n);
  ::pclose(pipe);
  CurlResult r;
  r.status = out.empty() ? 0 : std::atoi(out.c_str());
  r.headers = read_file(head);
  r.body = read_file(body);
  return r;
}

inline std::vector<std::string> bearer(const TestServer& s) {
  if (!s.token()) return {};
  return {"-H", "Authorization: Bearer " + *s.token()};
}

// Sends raw bytes and returns everything the server sends back until it closes (or `limit`).
inline std::string raw_exchange(const std::string& endpoint, const std::string& bytes,
                                std::chrono::milliseconds limit = std::chrono::seconds(10),
                                bool shutdown_send = false) {
  namespace net = boost::asio;
  namespace beast = boost::beast;
  net::io_context io;
  auto a = http::parse_listen_address(endpoint);
  std::string reply;
  std::array<char, 4096> buf{};
  auto exchange = [&](auto& stream) {
    net::write(stream.socket(), net::buffer(bytes));
    if (shutdown_send) stream.socket().shutdown(net::socket_base::shutdown_send);
    stream.expires_after(limit);
    std::function<void(beast::error_code, std::size_t)> on_read = [&](beast::error_code ec,
                                                                      std::size_t n) {
      reply.append(buf.data(), n);
      if (!ec) stream.async_read_some(net::buffer(buf), on_read);
    };
    stream.async_read_some(net::buffer(buf), on_read);
    io.run();
  };
  if (a->kind == http::ListenAddress::Kind::tcp) {
    beast::basic_stream<net::ip::tcp> stream(io);
    stream.socket().connect({net::ip::make_address(a->host), a->port});
    exchange(stream);
  } else {
    beast::basic_stream<net::local::stream_protocol> stream(io);
    stream.socket().connect(net::local::stream_protocol::endpoint(a->path));
    exchange(stream);
  }
  return reply;
}

inline int status_of(const std::string& raw_reply) {
  if (!raw_reply.starts_with("HTTP/1.1 ")) return 0;
  return std::atoi(raw_reply.c_str() + 9);
}

}  // namespace calstand::test
