// The HTTP server on real sockets (TCP 127.0.0.1:0 and a Unix socket) in front of a fake
// backend, driven by curl (child process), by the Beast client standctl uses, and by raw
// bytes. Checks every route, every error status, that refused requests reach no backend
// call, SSE order and end, limits on size, time and connection count, and clean stop.

#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <spdlog/sinks/ostream_sink.h>
#include <spdlog/spdlog.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>

#include <atomic>
#include <chrono>

#include "api/sse.hpp"
#include "test_server.hpp"
#include "tools/standctl/api_client.hpp"

namespace calstand::test {
namespace {

using namespace std::chrono_literals;

standctl::ApiClient client_for(const TestServer& s) {
  auto c = standctl::ApiClient::create(s.endpoint(), s.token(), 10s);
  if (!c) throw std::runtime_error(c.error().message);
  return std::move(*c);
}

class OnBothSockets : public ::testing::TestWithParam<std::string> {};
INSTANTIATE_TEST_SUITE_P(Http, OnBothSockets, ::testing::Values("tcp", "unix"));

struct CurlCase {
  std::string method, target, body;
  int status;
  std::string call;
};

TEST_P(OnBothSockets, EveryRouteReachesItsBackendCallThroughCurl) {
  TestServer s(GetParam());
  const std::vector<CurlCase> cases{
      {"GET", "/v1/health", "", 200, "health"},
      {"GET", "/v1/stand", "", 200, "stand"},
      {"POST", "/v1/sessions", R"({"plan":"quick","dut":"SN7","label":"L"})", 201,
       "create_session"},
      {"GET", "/v1/sessions", "", 200, "list_sessions"},
      {"GET", "/v1/sessions/s-1", "", 200, "get_session s-1"},
      {"POST", "/v1/sessions/s-1/abort", "", 200, "abort s-1"},
      {"POST", "/v1/sessions/s-1/resume", "", 200, "resume s-1"},
      {"POST", "/v1/sessions/s-1/confirm", "", 200, "confirm s-1"},
      {"GET", "/v1/sessions/s-1/result", "", 200, "result s-1"},
      {"GET", "/v1/sessions/s-1/positions.csv", "", 200, "positions_csv s-1"},
      {"GET", "/metrics", "", 200, "metrics"},
  };
  std::vector<std::string> expected_calls;
  for (const auto& c : cases) {
    auto args = bearer(s);
    args.insert(args.end(), {"-X", c.method});
    if (!c.body.empty())
      args.insert(args.end(), {"-H", "Content-Type: application/json", "--data-binary", c.body});
    const auto r = curl(s, c.target, args);
    EXPECT_EQ(r.status, c.status) << c.method << " " << c.target << ": " << r.body;
    expected_calls.push_back(c.call);
  }
  EXPECT_EQ(s.backend().calls(), expected_calls);
  EXPECT_EQ(s.backend().last_body()["dut"], "SN7");
}

TEST_P(OnBothSockets, ContentTypesPassThrough) {
  TestServer s(GetParam());
  auto r = curl(s, "/v1/sessions/s-1/positions.csv", bearer(s));
  EXPECT_EQ(r.status, 200);
  EXPECT_NE(r.headers.find("Content-Type: text/csv"), std::string::npos) << r.headers;
  EXPECT_EQ(r.body, "index,kind\n0,static\n");
  r = curl(s, "/metrics", bearer(s));
  EXPECT_NE(r.headers.find("Content-Type: text/plain; version=0.0.4"), std::string::npos)
      << r.headers;
  EXPECT_EQ(r.body, "standd_up 1\n");
}

TEST_P(OnBothSockets, EveryRouteThroughTheBeastClient) {
  TestServer s(GetParam());
  const auto c = client_for(s);
  auto r = c.request("POST", "/v1/sessions", R"({"plan": {"name": "inline"}})");
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r->status, 201);
  EXPECT_EQ(nlohmann::json::parse(r->body)["id"], "s-0001");
  for (const char* action : {"abort", "resume", "confirm"}) {
    r = c.request("POST", std::string("/v1/sessions/x1/") + action);
    ASSERT_TRUE(r.ok());
    EXPECT_EQ(r->status, 200);
  }
  r = c.request("GET", "/v1/sessions/x1");
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(nlohmann::json::parse(r->body)["state"], "moving");
  const std::vector<std::string> expected{"create_session", "abort x1", "resume x1", "confirm x1",
                                          "get_session x1"};
  EXPECT_EQ(s.backend().calls(), expected);
}

TEST_P(OnBothSockets, ErrorStatusesAreJsonAndRefusalsReachNoBackendCall) {
  TestServer s(GetParam());
  const auto c = client_for(s);
  auto r = c.request("GET", "/v1/nothing");
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->status, 404);
  EXPECT_TRUE(nlohmann::json::parse(r->body).contains("error"));

  r = c.request("DELETE", "/v1/sessions/s-1");
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->status, 405);
  EXPECT_EQ(r->allow, "GET");

  r = c.request("POST", "/v1/sessions", R"({"plan": "quick", })");
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->status, 400);
  auto j = nlohmann::json::parse(r->body);
  EXPECT_EQ(j["byte"], 19) << j;  // the '}' after the trailing comma is byte 19 (1-based)
  EXPECT_NE(j["error"].get<std::string>().find("byte 19"), std::string::npos);

  r = c.request("POST", "/v1/sessions", R"({"plan": "quick", "dut": 17})");
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->status, 400);
  EXPECT_EQ(nlohmann::json::parse(r->body)["field"], "dut");

  EXPECT_TRUE(s.backend().calls().empty());
}

TEST_P(OnBothSockets, BackendConflictsAndRefusalsPassThrough) {
  TestServer s(GetParam());
  s.backend().set_reply("create_session",
                        daemon::ApiReply::error(409, "busy: session s-0001 is moving"));
  s.backend().set_reply("resume",
                        daemon::ApiReply::error(409, "session s-2 is done, not interrupted"));
  auto args = bearer(s);
  args.insert(args.end(), {"--data-binary", R"({"plan":"quick"})"});
  auto r = curl(s, "/v1/sessions", args);
  EXPECT_EQ(r.status, 409);
  EXPECT_EQ(nlohmann::json::parse(r.body)["error"], "busy: session s-0001 is moving");

  s.backend().set_reply(
      "create_session",
      daemon::ApiReply::error(422, "plan leaves accelerometer nonorthogonality.xy unobservable"));
  r = curl(s, "/v1/sessions", args);
  EXPECT_EQ(r.status, 422);
  EXPECT_NE(r.body.find("nonorthogonality.xy"), std::string::npos);

  auto post = bearer(s);
  post.insert(post.end(), {"-X", "POST"});
  r = curl(s, "/v1/sessions/s-2/resume", post);
  EXPECT_EQ(r.status, 409);
}

TEST_P(OnBothSockets, OversizedBodiesGet413AndNoCall) {
  TestServer s(GetParam());
  const auto big = s.dir() / "big.json";
  {
    // Valid JSON just over 1 MiB: the size alone must refuse it.
    std::ofstream out(big);
    out << R"({"plan": "quick", "pad": ")" << std::string(1024 * 1024, 'x') << "\"}";
  }
  auto args = bearer(s);
  args.insert(args.end(),
              {"-H", "Content-Type: application/json", "--data-binary", "@" + big.string()});
  auto r = curl(s, "/v1/sessions", args);
  EXPECT_EQ(r.status, 413) << r.body;
  EXPECT_TRUE(nlohmann::json::parse(r.body).contains("error"));

  // Announced by Content-Length: refused on the header, before any body byte.
  std::string auth = s.token() ? "Authorization: Bearer " + *s.token() + "\r\n" : "";
  auto raw = raw_exchange(s.endpoint(), "POST /v1/sessions HTTP/1.1\r\nHost: x\r\n" + auth +
                                            "Content-Length: 1048577\r\n\r\n{");
  EXPECT_EQ(status_of(raw), 413) << raw;

  // Chunked, no length announced: refused once the chunks pass the limit.
  raw = raw_exchange(s.endpoint(), "POST /v1/sessions HTTP/1.1\r\nHost: x\r\n" + auth +
                                       "Transfer-Encoding: chunked\r\n\r\n200000\r\n" +
                                       std::string(0x200000, ' ') + "\r\n0\r\n\r\n");
  EXPECT_EQ(status_of(raw), 413) << raw.substr(0, 200);

  // A request line and fields over the header limit.
  raw = raw_exchange(s.endpoint(), "GET /v1/health HTTP/1.1\r\nHost: x\r\nX-Pad: " +
                                       std::string(64 * 1024, 'p') + "\r\n\r\n");
  EXPECT_EQ(status_of(raw), 431) << raw.substr(0, 200);

  // A body exactly at the limit is read and goes through.
  const std::string at_limit =
      R"({"plan": "quick", "pad": ")" + std::string(1024 * 1024 - 28, 'x') + "\"}";
  ASSERT_EQ(at_limit.size(), 1024u * 1024u);
  const auto c = client_for(s);
  auto ok = c.request("POST", "/v1/sessions", at_limit);
  ASSERT_TRUE(ok.ok());
  EXPECT_EQ(ok->status, 201);
  EXPECT_EQ(s.backend().calls(), std::vector<std::string>{"create_session"});
}

TEST_P(OnBothSockets, GarbageGets400AndNoCall) {
  TestServer s(GetParam());
  const std::vector<std::string> garbage{
      std::string("\x16\x03\x01\x02\x00\x01\x00\x01\xfc\x03\x03", 11) +
          "\r\n\r\n",  // a TLS ClientHello
      "HELLO\r\n\r\n",
      "GET /v1/health HTTP/1.1\r\nHost: x\r\nContent-Length: abc\r\n\r\n",
      "GET /v1/health HTTP/1.1\r\nHost: x\r\nContent-Length: 1\r\nContent-Length: 2\r\n\r\n",
      "GET /v1/health HTTP/1.1\r\nBad Header\r\n\r\n",
      "POST /v1/sessions HTTP/1.1\r\nTransfer-Encoding: chunked\r\n\r\nzz\r\n",
      std::string("GET /v1/he\0lth HTTP/1.1\r\n\r\n", 27),
  };
  for (const auto& g : garbage) {
    const auto reply = raw_exchange(s.endpoint(), g);
    EXPECT_EQ(status_of(reply), 400)
        << "for " << nlohmann::json(g).dump(-1, ' ', true, nlohmann::json::error_handler_t::replace)
        << ": " << reply;
    const auto body_at = reply.find("\r\n\r\n");
    ASSERT_NE(body_at, std::string::npos);
    EXPECT_TRUE(nlohmann::json::parse(reply.substr(body_at + 4)).contains("error"));
  }
  // Bytes that are not UTF-8 in the target and in a JSON body: echoed in the error, which
  // must still be valid JSON (nlohmann's dump throws on invalid UTF-8; that must not escape).
  std::string auth = s.token() ? "Authorization: Bearer " + *s.token() + "\r\n" : "";
  const std::string bad_body = "{\"plan\": \"\xff\xfe";
  for (const auto& request :
       {"GET /v1/\xff\xfe HTTP/1.1\r\nHost: x\r\n" + auth + "Connection: close\r\n\r\n",
        "POST /v1/sessions HTTP/1.1\r\nHost: x\r\n" + auth + "Content-Length: " +
            std::to_string(bad_body.size()) + "\r\nConnection: close\r\n\r\n" + bad_body}) {
    const auto reply = raw_exchange(s.endpoint(), request);
    const int status = status_of(reply);
    EXPECT_TRUE(status == 400 || status == 404) << reply;
    const auto body_at = reply.find("\r\n\r\n");
    ASSERT_NE(body_at, std::string::npos) << reply;
    EXPECT_TRUE(nlohmann::json::parse(reply.substr(body_at + 4)).contains("error"));
  }
  EXPECT_TRUE(s.backend().calls().empty());
  // …and the server still serves.
  EXPECT_EQ(curl(s, "/v1/health").status, 200);
}

// POST /v1/stand/reset's reply comes from the backend later (the table thread): the
// connection waits for it and sends it, and names the client to the backend for the audit log.
TEST_P(OnBothSockets, DeferredResetReplyReachesTheClient) {
  TestServer s(GetParam());
  std::vector<std::string> args = {"-X", "POST"};
  if (s.token()) args.insert(args.end(), {"-H", "Authorization: Bearer " + *s.token()});
  const auto r = curl(s, "/v1/stand/reset", args);
  EXPECT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(nlohmann::json::parse(r.body)["cleared"][0], "outer");
  EXPECT_EQ(s.backend().calls(), (std::vector<std::string>{"stand_reset"}));
  EXPECT_EQ(s.backend().last_reset_by().rfind(GetParam() == "tcp" ? "tcp:" : "unix:pid=", 0), 0u)
      << s.backend().last_reset_by();
  // Without the token a TCP client is refused before the backend hears of it.
  if (s.token()) {
    EXPECT_EQ(curl(s, "/v1/stand/reset", {"-X", "POST"}).status, 401);
  }
}

TEST_P(OnBothSockets, KeepAliveServesPipelinedRequestsOnOneConnection) {
  TestServer s(GetParam());
  std::string auth = s.token() ? "Authorization: Bearer " + *s.token() + "\r\n" : "";
  const auto reply = raw_exchange(s.endpoint(),
                                  "GET /v1/health HTTP/1.1\r\nHost: x\r\n\r\n"
                                  "GET /v1/stand HTTP/1.1\r\nHost: x\r\n" +
                                      auth +
                                      "\r\n"
                                      "GET /v1/sessions HTTP/1.1\r\nHost: x\r\n" +
                                      auth + "Connection: close\r\n\r\n");
  std::size_t responses = 0;
  for (std::size_t at = reply.find("HTTP/1.1 200"); at != std::string::npos;
       at = reply.find("HTTP/1.1 200", at + 1)) {
    ++responses;
  }
  EXPECT_EQ(responses, 3u) << reply;
  const std::vector<std::string> expected{"health", "stand", "list_sessions"};
  EXPECT_EQ(s.backend().calls(), expected);
}

TEST_P(OnBothSockets, BackendExceptionIs500AndTheServerCarriesOn) {
  TestServer s(GetParam());
  s.backend().throw_on("stand");
  auto r = curl(s, "/v1/stand", bearer(s));
  EXPECT_EQ(r.status, 500);
  EXPECT_NE(nlohmann::json::parse(r.body)["error"].get<std::string>().find("fake failure"),
            std::string::npos);
  EXPECT_EQ(curl(s, "/v1/health").status, 200);
}

// ---- Server-Sent Events ----

TEST_P(OnBothSockets, EventStreamArrivesInOrderAndEnds) {
  TestServer s(GetParam());
  auto args = bearer(s);
  args.push_back("-N");
  auto streamed =
      std::async(std::launch::async, [&] { return curl(s, "/v1/sessions/s-5/events", args); });
  ASSERT_TRUE(s.backend().wait_subscribers(1));
  for (int step = 1; step <= 3; ++step) {
    s.backend().emit("s-5", "step", {{"step", step}, {"steps", 3}});
  }
  s.backend().emit("s-5", "state", {{"state", "solving"}});
  s.backend().emit("s-5", "end", {{"state", "done"}});
  s.backend().emit("s-5", "step", {{"step", 99}});  // after the end: must not be sent
  ASSERT_EQ(streamed.wait_for(20s), std::future_status::ready)
      << "the stream did not end after 'end'";
  const auto r = streamed.get();
  EXPECT_EQ(r.status, 200);
  EXPECT_NE(r.headers.find("Content-Type: text/event-stream"), std::string::npos) << r.headers;
  http::SseParser parser;
  const auto events = parser.feed(r.body);
  std::vector<std::string> got;
  for (const auto& e : events) got.push_back(e.event + " " + e.data);
  const std::vector<std::string> expected{
      R"(state {"state":"moving","step":0})", R"(step {"step":1,"steps":3})",
      R"(step {"step":2,"steps":3})",         R"(step {"step":3,"steps":3})",
      R"(state {"state":"solving"})",         R"(end {"state":"done"})"};
  EXPECT_EQ(got, expected);
  EXPECT_TRUE(s.backend().wait_subscribers(0)) << "the subscription outlived the stream";
}

TEST_P(OnBothSockets, EventStreamThroughTheBeastClient) {
  TestServer s(GetParam());
  std::thread feeder([&] {
    if (!s.backend().wait_subscribers(1)) return;
    s.backend().emit("s-6", "step", {{"step", 1}});
    s.backend().emit("s-6", "end", {{"state", "aborted"}});
  });
  std::vector<std::string> names;
  const auto r =
      client_for(s).stream_events("/v1/sessions/s-6/events", [&](const http::SseEvent& e) {
        names.push_back(e.event);
        return true;
      });
  feeder.join();
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r->response.status, 200);
  EXPECT_EQ(r->end, standctl::ApiClient::StreamEnd::closed);
  EXPECT_EQ(r->last_event_id, "2");
  EXPECT_EQ(names, (std::vector<std::string>{"state", "step", "end"}));
}

// Every event has an `id:`; a client that comes back with Last-Event-ID gets the events after
// that id (the backend's replay), then the live ones; an id that is no number is as if absent.
TEST_P(OnBothSockets, LastEventIdReachesTheBackendAndTheReplayIsSent) {
  TestServer s(GetParam());
  const std::string auth = s.token() ? "Authorization: Bearer " + *s.token() + "\r\n" : "";
  const std::string get = "GET /v1/sessions/s-8/events HTTP/1.1\r\nHost: x\r\n" + auth;
  const auto ids_of = [](const std::string& raw) {
    http::SseParser parser;
    std::vector<std::string> ids;
    for (const auto& e : parser.feed(raw.substr(raw.find("\r\n\r\n") + 4)))
      ids.push_back(e.event + ":" + e.id);
    return ids;
  };
  std::thread feeder([&] {
    if (!s.backend().wait_subscribers(1)) return;
    for (int step = 1; step <= 3; ++step) s.backend().emit("s-8", "step", {{"step", step}});
  });
  auto raw = raw_exchange(s.endpoint(), get + "\r\n", 800ms);
  feeder.join();
  EXPECT_EQ(ids_of(raw), (std::vector<std::string>{"state:0", "step:1", "step:2", "step:3"}))
      << raw;
  EXPECT_NE(raw.find("id: 2\nevent: step\ndata: {\"step\":2}\n\n"), std::string::npos) << raw;
  ASSERT_TRUE(s.backend().wait_subscribers(0));

  std::thread ender([&] {
    if (!s.backend().wait_subscribers(1)) return;
    s.backend().emit("s-8", "end", {{"state", "done"}});
  });
  raw = raw_exchange(s.endpoint(), get + "Last-Event-ID: 1\r\n\r\n", 5000ms);
  ender.join();
  EXPECT_EQ(status_of(raw), 200) << raw;
  EXPECT_EQ(ids_of(raw), (std::vector<std::string>{"step:2", "step:3", "end:4"})) << raw;
  ASSERT_TRUE(s.backend().wait_subscribers(0));

  raw = raw_exchange(s.endpoint(), get + "Last-Event-ID: x1\r\n\r\n", 300ms);
  EXPECT_EQ(ids_of(raw), (std::vector<std::string>{"state:4"})) << raw;
  const auto calls = s.backend().calls();
  ASSERT_EQ(calls.size(), 3u);
  EXPECT_EQ(calls[0], "subscribe s-8");
  EXPECT_EQ(calls[1], "subscribe s-8 after 1");
  EXPECT_EQ(calls[2], "subscribe s-8");  // "x1" is no id: the state now
}

TEST_P(OnBothSockets, EventStreamKeepaliveAndClientLeaving) {
  TestServer s(GetParam());
  std::string auth = s.token() ? "Authorization: Bearer " + *s.token() + "\r\n" : "";
  // No events after the first: the keepalive comment (every 100 ms in test_limits) must show;
  // the client leaves after 1 s, and the server must drop the subscription.
  const auto raw = raw_exchange(
      s.endpoint(), "GET /v1/sessions/s-7/events HTTP/1.1\r\nHost: x\r\n" + auth + "\r\n", 1000ms);
  EXPECT_EQ(status_of(raw), 200);
  EXPECT_NE(raw.find("event: state\n"), std::string::npos);
  EXPECT_NE(raw.find(": keepalive\n\n"), std::string::npos);
  EXPECT_TRUE(s.backend().wait_subscribers(0));
}

TEST_P(OnBothSockets, EventStreamReaderThatNeverReadsIsDropped) {
  http::HttpLimits limits = test_limits();
  limits.max_sse_queue_bytes = 256 * 1024;
  TestServer s(GetParam(), std::string("t0ken-123"), limits);
  namespace net = boost::asio;
  net::io_context io;
  auto a = http::parse_listen_address(s.endpoint());
  std::string auth = s.token() ? "Authorization: Bearer " + *s.token() + "\r\n" : "";
  const std::string request = "GET /v1/sessions/s-9/events HTTP/1.1\r\nHost: x\r\n" + auth + "\r\n";
  net::ip::tcp::socket ts(io);
  net::local::stream_protocol::socket us(io);
  if (a->kind == http::ListenAddress::Kind::tcp) {
    ts.connect({net::ip::make_address(a->host), a->port});
    net::write(ts, net::buffer(request));
  } else {
    us.connect(net::local::stream_protocol::endpoint(a->path));
    net::write(us, net::buffer(request));
  }
  ASSERT_TRUE(s.backend().wait_subscribers(1));
  // 64 MiB of events to a client that reads none: more than any socket buffer holds, so the
  // server's queue fills and it must drop the client rather than grow without bound.
  const std::string blob(64 * 1024, 'x');
  for (int i = 0; i < 1024; ++i) s.backend().emit("s-9", "step", {{"step", i}, {"blob", blob}});
  EXPECT_TRUE(s.backend().wait_subscribers(0, std::chrono::seconds(30)))
      << "a client that never reads kept its subscription";
  EXPECT_EQ(curl(s, "/v1/health").status, 200);
}

TEST_P(OnBothSockets, EventStreamOfUnknownSessionIs404) {
  TestServer s(GetParam());
  const auto r = curl(s, "/v1/sessions/nope/events", bearer(s));
  EXPECT_EQ(r.status, 404);
  EXPECT_EQ(nlohmann::json::parse(r.body)["error"], "no session nope");
}

// ---- Limits in time and count ----

TEST_P(OnBothSockets, SlowClientIsCutOffAfterTheRequestTimeout) {
  TestServer s(GetParam());
  const auto t0 = std::chrono::steady_clock::now();
  // Half a request line, then silence: the server must close (request_timeout 1.5 s here);
  // raw_exchange would wait up to 30 s.
  const auto reply = raw_exchange(s.endpoint(), "GET /v1/health HTTP/1.1\r\nHost:", 30s);
  const auto waited = std::chrono::steady_clock::now() - t0;
  EXPECT_TRUE(reply.empty()) << reply;
  EXPECT_LT(waited, 20s) << "the server held a silent client far beyond its timeout";
  EXPECT_TRUE(s.backend().calls().empty());
}

// A raw client socket on the server's endpoint; on TCP bound to `from` when given (any
// 127.0.0.0/8 address is this host, so a test can be two peers).
int connect_raw(const std::string& endpoint, const char* from = nullptr) {
  const auto a = http::parse_listen_address(endpoint);
  int fd = -1;
  if (a->kind == http::ListenAddress::Kind::tcp) {
    fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
    sockaddr_in sa{};
    sa.sin_family = AF_INET;
    if (from) {
      ::inet_pton(AF_INET, from, &sa.sin_addr);
      if (::bind(fd, reinterpret_cast<sockaddr*>(&sa), sizeof sa) != 0)
        throw std::runtime_error("bind");
    }
    ::inet_pton(AF_INET, a->host.c_str(), &sa.sin_addr);
    sa.sin_port = htons(a->port);
    if (::connect(fd, reinterpret_cast<sockaddr*>(&sa), sizeof sa) != 0)
      throw std::runtime_error("connect");
  } else {
    fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
    sockaddr_un su{};
    su.sun_family = AF_UNIX;
    std::snprintf(su.sun_path, sizeof su.sun_path, "%s", a->path.c_str());
    if (::connect(fd, reinterpret_cast<sockaddr*>(&su), sizeof su) != 0)
      throw std::runtime_error("connect");
  }
  return fd;
}

// What the server did with a socket within `wait`: "open" (sent nothing, still connected),
// "closed" (EOF without a byte), or the bytes it sent.
std::string fate(int fd, std::chrono::milliseconds wait) {
  pollfd p{fd, POLLIN, 0};
  if (::poll(&p, 1, static_cast<int>(wait.count())) == 0) return "open";
  char buf[512];
  const auto n = ::recv(fd, buf, sizeof buf, 0);
  return n <= 0 ? "closed" : std::string(buf, static_cast<std::size_t>(n));
}

void send_all(int fd, const std::string& bytes) {
  ASSERT_EQ(::send(fd, bytes.data(), bytes.size(), MSG_NOSIGNAL),
            static_cast<ssize_t>(bytes.size()));
}

http::HttpLimits slot_limits(std::size_t total, std::size_t per_peer) {
  http::HttpLimits l = test_limits();
  l.max_connections = total;
  l.max_connections_per_peer = per_peer;
  l.header_timeout = 30s;  // idle connections stay until evicted, not timed out
  l.request_timeout = 30s;
  return l;
}

TEST_P(OnBothSockets, IdleConnectionsGiveTheirSlotsToNewcomers) {
  TestServer s(GetParam(), std::string("t0ken-123"), slot_limits(8, 8));
  // One client holds 24 idle connections on 8 slots: the 16 oldest get 408 and are closed, the
  // 8 newest are held, and a new client is answered at once.
  std::vector<int> fds;
  for (int i = 0; i < 24; ++i) fds.push_back(connect_raw(s.endpoint()));
  int evicted = 0;
  for (int i = 0; i < 24; ++i) {
    const std::string f = fate(fds[static_cast<std::size_t>(i)], i < 16 ? 5000ms : 200ms);
    if (i < 16) {
      EXPECT_TRUE(f.starts_with("HTTP/1.1 408 Request Timeout")) << "connection " << i << ": " << f;
      evicted += f.starts_with("HTTP/1.1 408");
    } else {
      EXPECT_EQ(f, "open") << "connection " << i;
    }
  }
  EXPECT_EQ(evicted, 16);
  EXPECT_EQ(s.connection_count(), 8u);
  EXPECT_EQ(curl(s, "/v1/health").status, 200);
  EXPECT_EQ(s.backend().calls(), std::vector<std::string>{"health"});
  for (int fd : fds) ::close(fd);
}

TEST_P(OnBothSockets, WhenEverySlotIsAnsweringTheNewcomerGets503) {
  TestServer s(GetParam(), std::string("t0ken-123"), slot_limits(4, 4));
  const std::string auth = s.token() ? "Authorization: Bearer " + *s.token() + "\r\n" : "";
  std::vector<int> streams;
  for (int i = 0; i < 4; ++i) {
    streams.push_back(connect_raw(s.endpoint()));
    send_all(streams.back(), "GET /v1/sessions/s-" + std::to_string(i) +
                                 "/events HTTP/1.1\r\nHost: x\r\n" + auth + "\r\n");
  }
  ASSERT_TRUE(s.backend().wait_subscribers(4));
  const int late = connect_raw(s.endpoint());
  EXPECT_TRUE(fate(late, 5000ms).starts_with("HTTP/1.1 503")) << "an event stream lost its slot";
  ::close(late);
  for (int fd : streams) ::close(fd);
  EXPECT_TRUE(s.backend().wait_subscribers(0));
  EXPECT_EQ(curl(s, "/v1/health").status, 200);
}

TEST(HttpSlots, APeerBeyondItsShareCannotCrowdOutOthers) {
  TestServer s("tcp", std::string("t0ken-123"), slot_limits(8, 4));
  const std::string auth = "Authorization: Bearer t0ken-123\r\n";
  std::vector<int> streams;
  for (int i = 0; i < 4; ++i) {
    streams.push_back(connect_raw(s.endpoint(), "127.0.0.1"));
    send_all(streams.back(),
             "GET /v1/sessions/s-" + std::to_string(i) + "/events HTTP/1.1\r\n" + auth + "\r\n");
  }
  ASSERT_TRUE(s.backend().wait_subscribers(4));
  // 127.0.0.1 holds its share, all busy: its fifth connection is refused although slots are
  // free; another address gets in.
  const int fifth = connect_raw(s.endpoint(), "127.0.0.1");
  EXPECT_TRUE(fate(fifth, 5000ms).starts_with("HTTP/1.1 503"));
  const int other = connect_raw(s.endpoint(), "127.0.0.2");
  send_all(other, "GET /v1/health HTTP/1.1\r\nConnection: close\r\n\r\n");
  EXPECT_TRUE(fate(other, 5000ms).starts_with("HTTP/1.1 200")) << "a second peer was locked out";
  for (int fd : streams) ::close(fd);
  ::close(fifth);
  ::close(other);
}

TEST_P(OnBothSockets, HeadersMustArriveWithinTheHeaderTimeout) {
  http::HttpLimits limits = test_limits();
  limits.header_timeout = 1000ms;
  limits.request_timeout = 30s;
  TestServer s(GetParam(), std::string("t0ken-123"), limits);
  const auto t0 = std::chrono::steady_clock::now();
  // Headers that never end: cut off by the header timeout (1 s), not the request timeout
  // (30 s, beyond raw_exchange's own 20 s).
  const auto reply = raw_exchange(s.endpoint(), "GET /v1/health HTTP/1.1\r\nX-Slow: a", 20s);
  EXPECT_TRUE(reply.empty()) << reply;
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 15s)
      << "a client trickling headers held its slot";
  // A body may take longer than the header timeout: it is bounded by the request timeout.
  const int fd = connect_raw(s.endpoint());
  const std::string auth = s.token() ? "Authorization: Bearer " + *s.token() + "\r\n" : "";
  send_all(fd, "POST /v1/sessions HTTP/1.1\r\nContent-Length: 15\r\nConnection: close\r\n" + auth +
                   "\r\n");
  std::this_thread::sleep_for(1500ms);
  send_all(fd, R"({"plan":"q"}   )");
  EXPECT_TRUE(fate(fd, 10000ms).starts_with("HTTP/1.1 201"));
  ::close(fd);
}

// Collects what spdlog writes while it lives (the default logger is swapped back after).
class LogCapture {
 public:
  LogCapture() : previous_(spdlog::default_logger()) {
    auto sink = std::make_shared<spdlog::sinks::ostream_sink_mt>(out_);
    spdlog::set_default_logger(std::make_shared<spdlog::logger>("capture", sink));
  }
  ~LogCapture() { spdlog::set_default_logger(previous_); }
  std::string text() {
    spdlog::default_logger()->flush();
    return out_.str();
  }

 private:
  std::ostringstream out_;
  std::shared_ptr<spdlog::logger> previous_;
};

TEST(HttpLog, RefusalsAreLoggedOnceAWindowNotOnceARequest) {
  LogCapture log;
  TestServer s("tcp", std::string("t0ken-123"));
  std::string requests;
  for (int i = 0; i < 300; ++i)
    requests += "GET /v1/stand HTTP/1.1\r\nAuthorization: Bearer nope\r\n\r\n";
  requests += "GET /v1/stand HTTP/1.1\r\nConnection: close\r\n\r\n";
  const auto reply = raw_exchange(s.endpoint(), requests, 20s);
  std::size_t answered = 0;
  for (auto p = reply.find("HTTP/1.1 401"); p != std::string::npos;
       p = reply.find("HTTP/1.1 401", p + 1))
    ++answered;
  EXPECT_EQ(answered, 301u);
  ASSERT_TRUE(s.stop());  // flushes the count of the open window
  const std::string text = log.text();
  std::size_t lines = 0;
  for (auto p = text.find("wrong bearer token"); p != std::string::npos;
       p = text.find("wrong bearer token", p + 1))
    ++lines;
  EXPECT_EQ(lines, 1u) << text.substr(0, 2000);
  EXPECT_NE(text.find("300 more refusals in the last 5 s: 300 × 401 unauthorized"),
            std::string::npos)
      << text;
}

TEST_P(OnBothSockets, ManyConcurrentClientsAllGetAnAnswer) {
  TestServer s(GetParam());
  std::atomic<int> ok{0};
  std::atomic<int> busy{0};
  std::atomic<int> failed{0};
  std::vector<std::thread> clients;
  for (int i = 0; i < 32; ++i) {
    clients.emplace_back([&] {
      const auto c = client_for(s);
      for (int k = 0; k < 5; ++k) {
        const auto r = c.request("GET", "/v1/stand");
        if (!r.ok())
          ++failed;
        else if (r->status == 200)
          ++ok;
        else if (r->status == 503 || r->status == 408)
          ++busy;  // refused, or evicted before its request
        else
          ++failed;
      }
    });
  }
  for (auto& t : clients) t.join();
  EXPECT_EQ(failed.load(), 0);
  EXPECT_EQ(ok.load() + busy.load(), 160);
  EXPECT_GT(ok.load(), 0);
  EXPECT_EQ(static_cast<int>(s.backend().calls().size()), ok.load());
}

TEST_P(OnBothSockets, StopEndsRunWithOpenConnectionsAndStreams) {
  TestServer s(GetParam());
  auto args = bearer(s);
  args.push_back("-N");
  auto streamed =
      std::async(std::launch::async, [&] { return curl(s, "/v1/sessions/s-8/events", args); });
  ASSERT_TRUE(s.backend().wait_subscribers(1));
  namespace net = boost::asio;
  net::io_context io;
  auto a = http::parse_listen_address(s.endpoint());
  net::local::stream_protocol::socket us(io);
  net::ip::tcp::socket ts(io);
  if (a->kind == http::ListenAddress::Kind::tcp)
    ts.connect({net::ip::make_address(a->host), a->port});
  else
    us.connect(net::local::stream_protocol::endpoint(a->path));
  EXPECT_TRUE(s.stop()) << "io_context::run did not return after stop()";
  EXPECT_EQ(streamed.wait_for(20s), std::future_status::ready);
  EXPECT_TRUE(s.backend().wait_subscribers(0));
}

// ---- Authentication (TCP) ----

TEST(HttpAuth, EveryRouteButHealthNeedsTheTokenOnTcp) {
  TestServer s("tcp", std::string("correct-horse"));
  const std::vector<std::pair<std::string, std::string>> routes{
      {"GET", "/v1/stand"},
      {"POST", "/v1/sessions"},
      {"GET", "/v1/sessions"},
      {"GET", "/v1/sessions/a"},
      {"POST", "/v1/sessions/a/abort"},
      {"POST", "/v1/sessions/a/resume"},
      {"POST", "/v1/sessions/a/confirm"},
      {"GET", "/v1/sessions/a/events"},
      {"GET", "/v1/sessions/a/result"},
      {"GET", "/v1/sessions/a/positions.csv"},
      {"GET", "/metrics"},
      {"GET", "/v1/unknown"}};
  for (const auto& token :
       {std::string(), std::string("Bearer wrong-horse"), std::string("Bearer correct-hors"),
        std::string("Basic Y29ycmVjdC1ob3JzZQ==")}) {
    for (const auto& [method, target] : routes) {
      std::vector<std::string> args{"-X", method, "--data-binary", R"({"plan":"quick"})"};
      if (!token.empty()) args.insert(args.end(), {"-H", "Authorization: " + token});
      const auto r = curl(s, target, args);
      EXPECT_EQ(r.status, 401) << method << " " << target << " with '" << token << "'";
      EXPECT_NE(r.headers.find("WWW-Authenticate: Bearer"), std::string::npos);
    }
  }
  EXPECT_TRUE(s.backend().calls().empty());
  EXPECT_EQ(curl(s, "/v1/health").status, 200);
  EXPECT_EQ(curl(s, "/v1/stand", {"-H", "Authorization: Bearer correct-horse"}).status, 200);
  const std::vector<std::string> expected{"health", "stand"};
  EXPECT_EQ(s.backend().calls(), expected);
}

TEST(HttpAuth, UnixSocketNeedsNoTokenAndIsMode0660) {
  TestServer s("unix");
  EXPECT_EQ(curl(s, "/v1/stand").status, 200);
  struct stat st {};
  ASSERT_EQ(::stat((s.dir() / "api.sock").c_str(), &st), 0);
  EXPECT_TRUE(S_ISSOCK(st.st_mode));
  EXPECT_EQ(st.st_mode & 0777, 0660u);
}

// ---- Start-up errors as values ----

TEST(HttpStart, TcpWithoutTokenIsRefused) {
  boost::asio::io_context io;
  FakeBackend backend(io);
  for (const auto& token : {std::optional<std::string>{}, std::optional<std::string>{""}}) {
    http::HttpServer server(io, backend, "tcp:127.0.0.1:0", token);
    const auto r = server.start();
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.error().message.find("bearer token"), std::string::npos) << r.error().message;
  }
}

TEST(HttpStart, BadAddressesAndBusyPortAreErrors) {
  boost::asio::io_context io;
  FakeBackend backend(io);
  http::HttpServer bad(io, backend, "udp:1.2.3.4:5", std::string("t"));
  EXPECT_FALSE(bad.start().ok());
  http::HttpServer first(io, backend, "tcp:127.0.0.1:0", std::string("t"));
  ASSERT_TRUE(first.start().ok());
  http::HttpServer second(io, backend, first.endpoint(), std::string("t"));
  const auto r = second.start();
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("bind"), std::string::npos) << r.error().message;
}

TEST(HttpStart, UnixSocketFileHandling) {
  const auto dir = make_temp_dir();
  const auto path = (dir / "api.sock").string();
  boost::asio::io_context io;
  FakeBackend backend(io);
  {
    // A socket file left by a dead daemon (bound, never unlinked) is replaced.
    const int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
    sockaddr_un sa{};
    sa.sun_family = AF_UNIX;
    std::strncpy(sa.sun_path, path.c_str(), sizeof sa.sun_path - 1);
    ASSERT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&sa), sizeof sa), 0);
    ::close(fd);
    ASSERT_TRUE(std::filesystem::exists(path));
  }
  {
    http::HttpServer server(io, backend, "unix:" + path, std::nullopt);
    const auto r = server.start();
    ASSERT_TRUE(r.ok()) << r.error().message;
    // A live listener is not stolen.
    http::HttpServer thief(io, backend, "unix:" + path, std::nullopt);
    const auto t = thief.start();
    ASSERT_FALSE(t.ok());
    EXPECT_NE(t.error().message.find("another process"), std::string::npos) << t.error().message;
    server.stop();
    EXPECT_FALSE(std::filesystem::exists(path)) << "stop() left the socket file";
  }
  {
    std::ofstream(path) << "not a socket";
    http::HttpServer server(io, backend, "unix:" + path, std::nullopt);
    const auto r = server.start();
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.error().message.find("not a socket"), std::string::npos) << r.error().message;
    EXPECT_EQ(read_file(path), "not a socket");  // and it is left alone
  }
  http::HttpServer missing_dir(io, backend, "unix:" + (dir / "no/such/dir/api.sock").string(),
                               std::nullopt);
  EXPECT_FALSE(missing_dir.start().ok());
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace calstand::test
