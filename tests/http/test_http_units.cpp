// Unit tests of the socket-free parts of the HTTP layer: constant-time compare, bearer
// parsing, listen addresses, JSON body checks, SSE framing round trip, Prometheus text, and
// the router against a fake backend (every route, every refusal without a backend call).

#include <gtest/gtest.h>

#include "api/listen_address.hpp"
#include "api/server/auth.hpp"
#include "api/server/json_body.hpp"
#include "api/server/prometheus.hpp"
#include "api/server/router.hpp"
#include "api/sse.hpp"
#include "fake_backend.hpp"

namespace calstand::test {
namespace {

using http::constant_time_equal;

TEST(ConstantTimeEqual, EqualAndUnequal) {
  EXPECT_TRUE(constant_time_equal("", ""));
  EXPECT_TRUE(constant_time_equal("s3cret-token", "s3cret-token"));
  EXPECT_FALSE(constant_time_equal("s3cret-token", "s3cret-tokeN"));  // last byte
  EXPECT_FALSE(constant_time_equal("X3cret-token", "s3cret-token"));  // first byte
  EXPECT_FALSE(constant_time_equal("s3cret", "s3cret-token"));        // a prefix
  EXPECT_FALSE(constant_time_equal("s3cret-token-and-more", "s3cret-token"));
  EXPECT_FALSE(constant_time_equal("", "x"));
  EXPECT_FALSE(constant_time_equal("x", ""));
  // Differences that cancel in a sum or a xor-of-bytes scheme must still be seen.
  EXPECT_FALSE(constant_time_equal(std::string("\x01\x02", 2), std::string("\x02\x01", 2)));
  EXPECT_FALSE(constant_time_equal(std::string("a\0", 2), "a"));
}

TEST(ConstantTimeEqual, EveryBytePositionMatters) {
  const std::string token(64, 'k');
  for (std::size_t i = 0; i < token.size(); ++i) {
    std::string other = token;
    other[i] = 'j';
    EXPECT_FALSE(constant_time_equal(other, token)) << "position " << i;
  }
}

TEST(BearerToken, Parsing) {
  EXPECT_EQ(http::bearer_token("Bearer abc").value_or("?"), "abc");
  EXPECT_EQ(http::bearer_token("bearer abc").value_or("?"), "abc");
  EXPECT_EQ(http::bearer_token("BEARER   abc  ").value_or("?"), "abc");
  EXPECT_FALSE(http::bearer_token("Basic abc"));
  EXPECT_FALSE(http::bearer_token("Bearer"));
  EXPECT_FALSE(http::bearer_token("Bearer "));
  EXPECT_FALSE(http::bearer_token("Bearerabc"));
  EXPECT_FALSE(http::bearer_token(""));
}

TEST(BearerAuth, HealthIsPublicEverythingElseNeedsTheToken) {
  const http::BearerAuth auth(std::string("tok"));
  EXPECT_TRUE(auth.allows("/v1/health", ""));
  EXPECT_FALSE(auth.allows("/v1/stand", ""));
  EXPECT_FALSE(auth.allows("/v1/stand", "Bearer wrong"));
  EXPECT_FALSE(auth.allows("/metrics", "Bearer to"));
  EXPECT_TRUE(auth.allows("/v1/stand", "Bearer tok"));
  EXPECT_FALSE(auth.allows("/v1/health/", ""));  // only the exact path is public
  const http::BearerAuth open(std::nullopt);
  EXPECT_TRUE(open.allows("/v1/sessions", ""));
}

TEST(ListenAddress, Forms) {
  auto u = http::parse_listen_address("unix:/run/standd/api.sock");
  ASSERT_TRUE(u.ok());
  EXPECT_EQ(u->kind, http::ListenAddress::Kind::unix_socket);
  EXPECT_EQ(u->path, "/run/standd/api.sock");
  auto t = http::parse_listen_address("tcp:127.0.0.1:8650");
  ASSERT_TRUE(t.ok());
  EXPECT_EQ(t->host, "127.0.0.1");
  EXPECT_EQ(t->port, 8650);
  EXPECT_EQ(t->to_string(), "tcp:127.0.0.1:8650");
  auto v6 = http::parse_listen_address("tcp:[::1]:0");
  ASSERT_TRUE(v6.ok());
  EXPECT_EQ(v6->host, "::1");
  EXPECT_EQ(v6->to_string(), "tcp:[::1]:0");
  for (const char* bad : {"", "unix:", "tcp:", "tcp:host", "tcp::80", "tcp:h:99999", "tcp:h:8x",
                          "http://x", "tcp:[::1:80"}) {
    auto r = http::parse_listen_address(bad);
    EXPECT_FALSE(r.ok()) << bad;
    if (!r.ok()) {
      EXPECT_NE(r.error().message.find("api address"), std::string::npos);
    }
  }
}

TEST(JsonBody, MalformedIsLocatedByByte) {
  auto r = http::parse_json_object(R"({"plan": quick})");
  ASSERT_TRUE(std::holds_alternative<http::JsonBodyError>(r));
  const auto& e = std::get<http::JsonBodyError>(r);
  ASSERT_TRUE(e.byte.has_value());
  EXPECT_EQ(*e.byte, 10u);  // nlohmann stops at the 'q' … 'u' of the bare word: byte 10 (1-based)
  EXPECT_NE(e.message.find("byte 10"), std::string::npos) << e.message;
  EXPECT_EQ(e.message.find("json.exception"), std::string::npos) << e.message;
}

TEST(JsonBody, ShapesAndDepth) {
  EXPECT_TRUE(std::holds_alternative<http::JsonBodyError>(http::parse_json_object("")));
  EXPECT_TRUE(std::holds_alternative<http::JsonBodyError>(http::parse_json_object("[1,2]")));
  EXPECT_TRUE(std::holds_alternative<nlohmann::json>(http::parse_json_object(R"({"a": "[[[["})")));
  const std::string deep = std::string(100000, '[') + std::string(100000, ']');
  auto r = http::parse_json_object(deep);
  ASSERT_TRUE(std::holds_alternative<http::JsonBodyError>(r));
  EXPECT_NE(std::get<http::JsonBodyError>(r).message.find("nested deeper"), std::string::npos);
}

TEST(JsonBody, SessionRequestFields) {
  using nlohmann::json;
  EXPECT_FALSE(http::check_session_request(json{{"plan", "quick"}}));
  EXPECT_FALSE(
      http::check_session_request(json{{"plan", {{"name", "x"}}}, {"dut", "SN1"}, {"label", "l"}}));
  auto missing = http::check_session_request(json::object());
  ASSERT_TRUE(missing);
  EXPECT_EQ(missing->field.value_or(""), "plan");
  auto number = http::check_session_request(json{{"plan", 5}});
  ASSERT_TRUE(number);
  EXPECT_EQ(number->field.value_or(""), "plan");
  auto empty = http::check_session_request(json{{"plan", ""}});
  ASSERT_TRUE(empty);
  auto dut = http::check_session_request(json{{"plan", "quick"}, {"dut", 42}});
  ASSERT_TRUE(dut);
  EXPECT_EQ(dut->field.value_or(""), "dut");
  EXPECT_EQ(dut->to_json()["field"], "dut");
}

TEST(Sse, FormatThenParseRoundTripsAcrossArbitrarySplits) {
  const std::vector<std::pair<std::string, nlohmann::json>> sent{
      {"state", {{"state", "moving"}, {"step", 0}}},
      {"step", {{"step", 1}, {"note", "line1\nline2"}}},  // a newline inside a JSON string
      {"end", {{"state", "done"}}}};
  std::string wire = http::format_sse_keepalive();
  std::uint64_t next_id = 41;
  for (const auto& [name, data] : sent) wire += http::format_sse_event(next_id++, name, data);
  for (std::size_t split = 1; split < 7; ++split) {  // feed in pieces of every small size
    http::SseParser parser;
    std::vector<http::SseEvent> got;
    for (std::size_t i = 0; i < wire.size(); i += split) {
      for (auto& e : parser.feed(std::string_view(wire).substr(i, split)))
        got.push_back(std::move(e));
    }
    ASSERT_EQ(got.size(), sent.size()) << "split " << split;
    for (std::size_t i = 0; i < sent.size(); ++i) {
      EXPECT_EQ(got[i].event, sent[i].first);
      EXPECT_EQ(nlohmann::json::parse(got[i].data), sent[i].second);
      EXPECT_EQ(got[i].id, std::to_string(41 + i));
    }
    EXPECT_EQ(parser.last_event_id(), "43");
  }
}

TEST(Sse, IdIsKeptAcrossEventsAndTakenOnlyAtDispatch) {
  http::SseParser parser;
  auto got = parser.feed("id: 7\nevent: state\ndata: {}\n\n");
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].id, "7");
  // An event without an id field keeps the last id (the standard's "last event ID").
  got = parser.feed("event: step\ndata: {}\n\n: keepalive\n\n");
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].id, "7");
  EXPECT_EQ(parser.last_event_id(), "7");
  // An event cut off before its blank line was not received: its id is not the last one.
  got = parser.feed("id: 8\nevent: step\ndata: {}\n");
  EXPECT_TRUE(got.empty());
  EXPECT_EQ(parser.last_event_id(), "7");
  got = parser.feed("\n");
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(parser.last_event_id(), "8");
  // An id holding NUL is ignored; "id:" alone sets the empty id.
  got = parser.feed(std::string("id: 9\0x\ndata: {}\n\n", 18));
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].id, "8");
  got = parser.feed("id\ndata: {}\n\n");
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(parser.last_event_id(), "");
}

TEST(Sse, EventNameCannotInjectFields) {
  const auto text = http::format_sse_event(1, "step\ndata: forged", {{"x", 1}});
  http::SseParser parser;
  const auto got = parser.feed(text);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].data, R"({"x":1})");
}

TEST(Sse, CrLfAndMultiLineData) {
  http::SseParser parser;
  const auto got = parser.feed("event: a\r\ndata: 1\r\ndata: 2\r\n\r\n: c\n\ndata: x\n\n");
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[0].event, "a");
  EXPECT_EQ(got[0].data, "1\n2");
  EXPECT_EQ(got[1].event, "message");
}

TEST(Prometheus, TextFormat) {
  http::PrometheusText m;
  m.family("standd_sessions_total", "counter", "Sessions started\nsince boot");
  m.sample("standd_sessions_total", 3);
  m.family("standd_move_seconds", "summary", "Move time");
  m.sample("standd_move_seconds_sum", 1.5);
  m.sample("standd_table_axis_deg", -12.25, {{"axis", "outer"}, {"note", "a\"b\\c\nd"}});
  m.sample("standd_x", std::numeric_limits<double>::infinity());
  EXPECT_EQ(m.str(),
            "# HELP standd_sessions_total Sessions started\\nsince boot\n"
            "# TYPE standd_sessions_total counter\n"
            "standd_sessions_total 3\n"
            "# HELP standd_move_seconds Move time\n"
            "# TYPE standd_move_seconds summary\n"
            "standd_move_seconds_sum 1.5\n"
            "standd_table_axis_deg{axis=\"outer\",note=\"a\\\"b\\\\c\\nd\"} -12.25\n"
            "standd_x +Inf\n");
  EXPECT_THROW(m.sample("bad-name", 1), std::invalid_argument);
  EXPECT_THROW(m.sample("ok", 1, {{"0bad", "v"}}), std::invalid_argument);
  EXPECT_THROW(m.family("ok", "meter", "h"), std::invalid_argument);
  EXPECT_EQ(http::prometheus_number(std::nan("")), "NaN");
  EXPECT_EQ(http::prometheus_number(1e20), "1e+20");
}

// ---- Router: every route to its backend call, every refusal without one ----

struct RouteCase {
  const char* method;
  const char* target;
  const char* body;
  int status;
  const char* call;  // expected backend call, "" for none
};

class RouterRoutes : public ::testing::TestWithParam<RouteCase> {};

TEST_P(RouterRoutes, MapsToBackend) {
  const auto& c = GetParam();
  boost::asio::io_context io;
  FakeBackend backend(io);
  http::Router router(backend);
  const auto r = router.route({c.method, c.target, c.body});
  EXPECT_EQ(r.reply.status, c.status) << r.reply.body;
  const auto calls = backend.calls();
  if (std::string(c.call).empty()) {
    EXPECT_TRUE(calls.empty()) << calls.front();
  } else {
    ASSERT_EQ(calls.size(), 1u);
    EXPECT_EQ(calls[0], c.call);
  }
  if (c.status >= 400) {
    EXPECT_TRUE(nlohmann::json::parse(r.reply.body).contains("error")) << r.reply.body;
  }
  if (c.status == 405) {
    ASSERT_EQ(r.headers.size(), 1u);
    EXPECT_EQ(r.headers[0].first, "Allow");
  }
}

INSTANTIATE_TEST_SUITE_P(
    AllRoutes, RouterRoutes,
    ::testing::Values(
        RouteCase{"GET", "/v1/health", "", 200, "health"},
        RouteCase{"GET", "/v1/stand", "", 200, "stand"},
        RouteCase{"POST", "/v1/sessions", R"({"plan":"quick","dut":"SN7"})", 201, "create_session"},
        RouteCase{"GET", "/v1/sessions", "", 200, "list_sessions"},
        RouteCase{"GET", "/v1/sessions?state=done", "", 200, "list_sessions"},
        RouteCase{"GET", "/v1/sessions/s-1", "", 200, "get_session s-1"},
        RouteCase{"POST", "/v1/sessions/s-1/abort", "", 200, "abort s-1"},
        RouteCase{"POST", "/v1/sessions/s-1/resume", "", 200, "resume s-1"},
        RouteCase{"POST", "/v1/sessions/s-1/confirm", "{}", 200, "confirm s-1"},
        RouteCase{"GET", "/v1/sessions/s-1/result", "", 200, "result s-1"},
        RouteCase{"GET", "/v1/sessions/s-1/positions.csv", "", 200, "positions_csv s-1"},
        RouteCase{"GET", "/metrics", "", 200, "metrics"},
        RouteCase{"GET", "/v1/plans", "", 200, "list_plans"},
        RouteCase{"GET", "/v1/plans/two-axis-24", "", 200, "get_plan two-axis-24"},
        RouteCase{"GET", "/v1/sessions/s-1/samples/003.npy", "", 200, "samples_npy s-1 3"},
        RouteCase{"GET", "/v1/sessions/s-1/samples/12.npy", "", 200, "samples_npy s-1 12"},
        RouteCase{"GET", "/v1/sessions/s-1/samples/x.npy", "", 404, ""},
        RouteCase{"GET", "/v1/sessions/s-1/samples/1234567.npy", "", 404, ""},
        RouteCase{"GET", "/v1/sessions/s-1/samples/3.csv", "", 404, ""},
        RouteCase{"GET", "/v1/plans/..", "", 400, ""}, RouteCase{"POST", "/v1/plans", "", 405, ""},
        // refusals: nothing reaches the backend
        RouteCase{"GET", "/v2/health", "", 404, ""}, RouteCase{"GET", "/", "", 404, ""},
        RouteCase{"GET", "/v1/sessions/s-1/nothing", "", 404, ""},
        RouteCase{"GET", "/v1/sessions/s-1/abort/x", "", 404, ""},
        RouteCase{"GET", "/v1/sessions/../etc", "", 400, ""},
        RouteCase{"GET", "/v1/sessions/a%2Fb", "", 400, ""}, RouteCase{"GET", "*", "", 400, ""},
        RouteCase{"DELETE", "/v1/sessions", "", 405, ""},
        RouteCase{"PUT", "/v1/health", "", 405, ""},
        RouteCase{"GET", "/v1/sessions/s-1/abort", "", 405, ""},
        RouteCase{"POST", "/v1/sessions/s-1/events", "", 405, ""},
        RouteCase{"POST", "/metrics", "", 405, ""}, RouteCase{"POST", "/v1/sessions", "", 400, ""},
        RouteCase{"POST", "/v1/sessions", "{\"plan\":", 400, ""},
        RouteCase{"POST", "/v1/sessions", "[]", 400, ""},
        RouteCase{"POST", "/v1/sessions", R"({"plan": 3})", 400, ""},
        RouteCase{"POST", "/v1/sessions", R"({"plan": "q", "label": []})", 400, ""},
        // bytes that are not UTF-8, echoed into error messages, must still give JSON
        RouteCase{"GET", "/v1/\xff\xfe", "", 404, ""},
        RouteCase{"GET", "/v1/sessions/\xc3\x28", "", 400, ""},
        RouteCase{"\xff", "/v1/health", "", 405, ""},
        RouteCase{"POST", "/v1/sessions", "{\"plan\": \xff\xfe", 400, ""},
        RouteCase{"POST", "/v1/sessions", "{\"plan\": \"\xff\"", 400, ""}));

TEST(Router, StandResetAnswersLaterAndLivenessAlways) {
  boost::asio::io_context io;
  FakeBackend backend(io);
  http::Router router(backend);
  const auto r = router.route({"POST", "/v1/stand/reset", "", "unix:pid=7,uid=0"});
  ASSERT_TRUE(r.deferred);
  EXPECT_TRUE(backend.calls().empty());  // nothing happens until the connection asks
  std::optional<daemon::ApiReply> got;
  r.deferred([&](daemon::ApiReply reply) { got = std::move(reply); });
  EXPECT_FALSE(got.has_value());  // the reply comes from the io_context, later
  io.run();
  ASSERT_TRUE(got.has_value());
  EXPECT_EQ(got->status, 200);
  EXPECT_EQ(nlohmann::json::parse(got->body)["cleared"][0], "outer");
  EXPECT_EQ(backend.last_reset_by(), "unix:pid=7,uid=0");
  EXPECT_EQ(router.route({"GET", "/v1/stand/reset", ""}).reply.status, 405);
  const auto live = router.route({"GET", "/v1/health/live", ""});
  EXPECT_EQ(live.reply.status, 200);
  EXPECT_EQ(nlohmann::json::parse(live.reply.body)["status"], "alive");
  EXPECT_EQ(backend.calls(), (std::vector<std::string>{"stand_reset"}));
  http::BearerAuth auth(std::string("secret"));
  EXPECT_TRUE(auth.allows("/v1/health/live", ""));
  EXPECT_FALSE(auth.allows("/v1/stand/reset", ""));
}

TEST(Router, EventsRouteAsksForAStream) {
  boost::asio::io_context io;
  FakeBackend backend(io);
  http::Router router(backend);
  const auto r = router.route({"GET", "/v1/sessions/s-9/events", ""});
  ASSERT_TRUE(r.events_for.has_value());
  EXPECT_EQ(*r.events_for, "s-9");
  EXPECT_TRUE(backend.calls().empty());  // the connection subscribes, not the router
}

TEST(Router, BackendRepliesPassThroughAndExceptionsBecome500) {
  boost::asio::io_context io;
  FakeBackend backend(io);
  backend.set_reply("create_session", daemon::ApiReply::error(409, "busy: session s-1 running"));
  http::Router router(backend);
  auto r = router.route({"POST", "/v1/sessions", R"({"plan":"quick"})"});
  EXPECT_EQ(r.reply.status, 409);
  EXPECT_EQ(nlohmann::json::parse(r.reply.body)["error"], "busy: session s-1 running");
  backend.throw_on("stand");
  r = router.route({"GET", "/v1/stand", ""});
  EXPECT_EQ(r.reply.status, 500);
  EXPECT_NE(r.reply.body.find("fake failure"), std::string::npos);
}

TEST(Router, BodyIsForwardedParsed) {
  boost::asio::io_context io;
  FakeBackend backend(io);
  http::Router router(backend);
  const auto body =
      R"({"plan": {"name": "inline", "step": [{"angles_deg": {"outer": 90}}]}, "label": "L"})";
  ASSERT_EQ(router.route({"POST", "/v1/sessions", body}).reply.status, 201);
  EXPECT_EQ(backend.last_body(), nlohmann::json::parse(body));
}

}  // namespace
}  // namespace calstand::test
