// Unit tests of what keeps a careless or hostile client from hurting standd (issue 11), all
// without sockets or clocks: strict request bodies (duplicate keys, oversized or unprintable
// dut/label, numbers beyond a double), terminal-safe text, the slot policy that evicts idle
// connections for newcomers, and the rate limit of refusal log lines.

#include <gtest/gtest.h>

#include <chrono>

#include "api/server/connection_slots.hpp"
#include "api/server/json_body.hpp"
#include "api/server/refusal_log.hpp"
#include "api/server/router.hpp"
#include "common/safe_text.hpp"
#include "fake_backend.hpp"

namespace calstand::test {
namespace {

using nlohmann::json;

const http::JsonBodyError* body_error(const std::variant<json, http::JsonBodyError>& r) {
  return std::get_if<http::JsonBodyError>(&r);
}

TEST(StrictJson, DuplicateKeysAreRefusedWithTheirPath) {
  const auto top = http::parse_json_object(R"({"plan": "nope", "plan": "fast"})");
  ASSERT_TRUE(body_error(top));
  EXPECT_EQ(body_error(top)->field.value_or(""), "plan");
  EXPECT_NE(body_error(top)->message.find("'plan' appears twice"), std::string::npos)
      << body_error(top)->message;

  const auto nested = http::parse_json_object(
      R"({"plan": {"name": "x", "step": [{"angles_deg": {"outer": 1}},
                                          {"angles_deg": {"outer": 2, "outer": 3}}]}})");
  ASSERT_TRUE(body_error(nested));
  EXPECT_EQ(body_error(nested)->field.value_or(""), "plan.step[1].angles_deg.outer");

  // The same key in different objects, and keys that only look alike, are fine.
  EXPECT_FALSE(body_error(http::parse_json_object(
      R"({"plan": {"name": "a", "step": [{"x": 1}, {"x": 2}]}, "name": "b", "Plan": 1})")));
  EXPECT_FALSE(body_error(http::parse_json_object(R"({"a": [[{"k": 1}], [{"k": 2}]], "k": 0})")));
}

TEST(StrictJson, ANumberBeyondADoubleIsA400NotAnException) {
  // Found by fuzz/fuzz_http_request: nlohmann throws out_of_range (not parse_error) here.
  std::variant<json, http::JsonBodyError> r;
  ASSERT_NO_THROW(r = http::parse_json_object(R"({"plan": "q", "dut": 1E400})"));
  ASSERT_TRUE(body_error(r));
  EXPECT_NE(body_error(r)->message.find("number overflow"), std::string::npos)
      << body_error(r)->message;

  boost::asio::io_context io;
  FakeBackend backend(io);
  http::Router router(backend);
  EXPECT_EQ(router.route({"POST", "/v1/sessions", R"({"plan": 3333E3333333})"}).reply.status, 400);
  EXPECT_TRUE(backend.calls().empty());
}

TEST(StrictJson, DutAndLabelAreBoundedAndPrintable) {
  const std::string at_limit(http::kMaxTextFieldBytes, 'x');
  EXPECT_FALSE(
      http::check_session_request(json{{"plan", "q"}, {"dut", at_limit}, {"label", at_limit}}));
  EXPECT_FALSE(
      http::check_session_request(json{{"plan", "q"}, {"label", "Prüfung 3 — Nachtlauf °C"}}));
  const std::string megabyte(1024 * 1024, 'A');
  for (const char* key : {"dut", "label"}) {
    for (const std::string& bad : {at_limit + "x", megabyte, std::string("SN\x1b[2J"),
                                   std::string("a\nb"), std::string("tab\there"),
                                   std::string("c1 \xc2\x9b"
                                               "31m"),
                                   std::string("del\x7f")}) {
      const auto e = http::check_session_request(json{{"plan", "q"}, {key, bad}});
      ASSERT_TRUE(e) << key << " = " << json(bad).dump();
      EXPECT_EQ(e->field.value_or(""), key);
    }
  }
  const auto long_one = http::check_session_request(json{{"plan", "q"}, {"dut", at_limit + "x"}});
  EXPECT_NE(long_one->message.find("257 bytes, at most 256"), std::string::npos)
      << long_one->message;
}

TEST(SafeText, ControlCharactersAndMalformedUtf8) {
  EXPECT_EQ(first_unprintable("plain ASCII, ünïcödé, 中文, 😀"), std::nullopt);
  EXPECT_EQ(first_unprintable("ab\x1b[0m"), 2u);
  EXPECT_EQ(first_unprintable("\x07"), 0u);
  EXPECT_EQ(first_unprintable("x\xc2\x85y"), 1u);        // U+0085 NEL, a C1 control
  EXPECT_EQ(first_unprintable("\xc0\xaf"), 0u);          // overlong '/'
  EXPECT_EQ(first_unprintable("\xed\xa0\x80"), 0u);      // a UTF-16 surrogate
  EXPECT_EQ(first_unprintable("ok\xe2\x82"), 2u);        // truncated sequence
  EXPECT_EQ(first_unprintable("\xf4\x90\x80\x80"), 0u);  // beyond U+10FFFF
  EXPECT_EQ(terminal_safe("\x1b]0;title\x07label\xc2\x9b"
                          "2J é"),
            "?]0;title?label?2J é");
  EXPECT_EQ(terminal_safe("\xff\xfeok"), "??ok");
}

// ---- ConnectionSlots ----

using http::ConnectionSlots;
using Verdict = ConnectionSlots::Verdict;

TEST(ConnectionSlots, AdmitsUntilFullThenEvictsTheOldestIdle) {
  ConnectionSlots slots(3, 3);
  for (std::uint64_t id = 1; id <= 3; ++id) {
    ASSERT_EQ(slots.admit("tcp:10.0.0.1").verdict, Verdict::admit);
    slots.add(id, "tcp:10.0.0.1");
  }
  // Full: the oldest idle (1) goes; once 1 answers a request, 2 is the oldest idle.
  auto d = slots.admit("tcp:10.0.0.2");
  EXPECT_EQ(d.verdict, Verdict::evict);
  EXPECT_EQ(d.evict_id, 1u);
  slots.set_busy(1);
  EXPECT_EQ(slots.admit("tcp:10.0.0.2").evict_id, 2u);
  // Idle again after its reply: now the newest idle, so 2 is still first to go.
  slots.set_idle(1);
  EXPECT_EQ(slots.admit("tcp:10.0.0.2").evict_id, 2u);
  slots.set_busy(2);
  slots.set_busy(3);
  EXPECT_EQ(slots.admit("tcp:10.0.0.2").evict_id, 1u);
  slots.set_busy(1);
  EXPECT_EQ(slots.admit("tcp:10.0.0.2").verdict, Verdict::refuse);  // everyone is answering
  slots.remove(3);
  EXPECT_EQ(slots.admit("tcp:10.0.0.2").verdict, Verdict::admit);
  slots.remove(3);  // idempotent
  EXPECT_EQ(slots.size(), 2u);
}

TEST(ConnectionSlots, APeerAtItsShareGivesUpItsOwnSlot) {
  ConnectionSlots slots(10, 2);
  slots.add(1, "uid:1000");
  slots.add(2, "uid:0");
  slots.add(3, "uid:1000");
  // uid 1000 holds its share: its own oldest idle goes, never uid 0's (older) one.
  auto d = slots.admit("uid:1000");
  EXPECT_EQ(d.verdict, Verdict::evict);
  EXPECT_EQ(d.evict_id, 1u);
  // Both of its connections busy (event streams): it is refused, others still get in.
  slots.set_busy(1);
  slots.set_busy(3);
  EXPECT_EQ(slots.admit("uid:1000").verdict, Verdict::refuse);
  EXPECT_EQ(slots.admit("uid:0").verdict, Verdict::admit);
  EXPECT_EQ(slots.count("uid:1000"), 2u);
  slots.remove(1);
  EXPECT_EQ(slots.count("uid:1000"), 1u);
  EXPECT_EQ(slots.admit("uid:1000").verdict, Verdict::admit);
}

// ---- RefusalCounter ----

TEST(RefusalCounter, OneLineAWindowThenACountByKind) {
  using namespace std::chrono_literals;
  http::RefusalCounter c(5s);
  const auto t0 = http::RefusalCounter::Clock::time_point{} + 100s;
  EXPECT_TRUE(c.note("401 unauthorized", t0));  // the first is logged in full
  for (int i = 1; i < 3000; ++i) EXPECT_FALSE(c.note("401 unauthorized", t0 + i * 1ms));
  EXPECT_FALSE(c.note("413 body too large", t0 + 3s));
  EXPECT_EQ(c.summary(t0 + 4s), std::nullopt);  // the window is still open
  ASSERT_TRUE(c.window_end());
  EXPECT_EQ(*c.window_end(), t0 + 5s);
  const auto line = c.summary(t0 + 5s);
  ASSERT_TRUE(line);
  EXPECT_EQ(
      *line,
      "http: 3000 more refusals in the last 5 s: 2999 × 401 unauthorized, 1 × 413 body too large");
  EXPECT_EQ(c.summary(t0 + 20s), std::nullopt);       // counted once
  EXPECT_TRUE(c.note("401 unauthorized", t0 + 21s));  // a new window starts in full
  EXPECT_EQ(c.flush(), std::nullopt);                 // nothing counted in it yet
}

}  // namespace
}  // namespace calstand::test
