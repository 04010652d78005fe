// standctl, the real executable as a child process, against the HTTP server and the fake
// backend of test_server.hpp: each command's request and backend call, its output (tables,
// --json, progress lines), exit codes 0/1/2, and the JUnit report read back with Python's
// xml.etree (so "well-formed" is judged by a parser we did not write).

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <atomic>
#include <functional>
#include <mutex>
#include <thread>

#include "test_server.hpp"
#include "tools/standctl/event_stream_decoder.hpp"
#include "tools/standctl/junit.hpp"
#include "tools/standctl/progress.hpp"
#include "tools/standctl/text_table.hpp"

namespace calstand::test {
namespace {

using nlohmann::json;
using namespace std::chrono_literals;

struct Run {
  int code = -1;
  std::string out, err;
};

const std::string kStandctl = std::string(CALSTAND_BINARY_DIR) + "/tools/standctl/standctl";

// Runs standctl with `args`; `env` is prepended (VAR=value …). --api is not added: tests
// pass it, or STANDD_API in env.
Run standctl(const TestServer& s, const std::vector<std::string>& args,
             const std::string& env = "") {
  const auto out = s.dir() / "standctl.out";
  const auto err = s.dir() / "standctl.err";
  std::string cmd = "env -u STANDD_TOKEN_FILE -u STANDD_API " + env + " " + shell_quote(kStandctl);
  for (const auto& a : args) cmd += " " + shell_quote(a);
  cmd += " >" + shell_quote(out.string()) + " 2>" + shell_quote(err.string()) + " </dev/null";
  const int status = std::system(cmd.c_str());
  Run r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = read_file(out);
  r.err = read_file(err);
  return r;
}

// Runs a whole shell command line (for wrappers like `script`), output captured.
Run standctl_via(const TestServer& s, const std::string& command) {
  const auto out = s.dir() / "wrapped.out";
  const int status =
      std::system((command + " >" + shell_quote(out.string()) + " 2>&1 </dev/null").c_str());
  Run r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = read_file(out);
  return r;
}

std::vector<std::string> api(const TestServer& s, std::vector<std::string> rest) {
  std::vector<std::string> args{"--api", s.endpoint()};
  if (s.token()) {
    const auto tok = s.dir() / "token";
    std::ofstream(tok) << *s.token() << "\n";  // a trailing newline, as `echo` writes it
    std::filesystem::permissions(
        tok, std::filesystem::perms::owner_read | std::filesystem::perms::owner_write);
    args.insert(args.end(), {"--token-file", tok.string()});
  }
  args.insert(args.end(), rest.begin(), rest.end());
  return args;
}

json session_view(const std::string& id, const std::string& state, int step, int steps,
                  const std::string& outcome = "") {
  json j{{"id", id},        {"state", state},
         {"step", step},    {"steps", steps},
         {"eta_s", 12.0},   {"error", ""},
         {"plan", "quick"}, {"dut", "SN1"},
         {"label", "L"},    {"created", "2026-12-12T10:00:00Z"}};
  if (!outcome.empty()) j["outcome"] = outcome;
  return j;
}

class StandctlOnBoth : public ::testing::TestWithParam<std::string> {};
INSTANTIATE_TEST_SUITE_P(Standctl, StandctlOnBoth, ::testing::Values("tcp", "unix"));

TEST_P(StandctlOnBoth, StatusTableAndJson) {
  TestServer s(GetParam());
  s.backend().set_reply(
      "health",
      daemon::ApiReply::json(
          200, {{"status", "ok"}, {"version", "0.1.0"}, {"station", "stand-1"}, {"busy", false}}));
  s.backend().set_reply(
      "stand",
      daemon::ApiReply::json(
          200, {{"station", "stand-1"},
                {"table",
                 {{"connected", true},
                  {"modbus_errors", 2},
                  {"axes",
                   {{"outer", {{"encoder_deg", 90.001}, {"in_position", true}, {"fault", false}}},
                    {"inner", {{"encoder_deg", -0.5}, {"in_position", false}, {"fault", true}}}}}}},
                {"imu",
                 {{"source", "slcan /dev/pts/3"},
                  {"rate_hz", 1000.0},
                  {"frames", 12345},
                  {"errors", 0}}}}));
  auto r = standctl(s, api(s, {"status"}));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("standd 0.1.0"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("station stand-1"), std::string::npos);
  EXPECT_NE(r.out.find("table: connected, Modbus errors 2"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("AXIS"), std::string::npos);
  EXPECT_NE(r.out.find("90.001"), std::string::npos);
  EXPECT_NE(r.out.find("1000 Hz"), std::string::npos);
  r = standctl(s, api(s, {"status", "--json"}));
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = json::parse(r.out);
  EXPECT_EQ(j["stand"]["table"]["axes"]["inner"]["fault"], true);
  EXPECT_EQ(j["health"]["version"], "0.1.0");
}

TEST_P(StandctlOnBoth, CalibrateSendsNameDutAndLabel) {
  TestServer s(GetParam());
  s.backend().set_reply("create_session",
                        daemon::ApiReply::json(201, session_view("s-0042", "queued", 0, 6)));
  const auto r = standctl(
      s, api(s, {"calibrate", "--plan", "six_position", "--dut", "SN-77", "--label", "lot 3"}));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("session s-0042 queued"), std::string::npos) << r.out;
  EXPECT_EQ(s.backend().last_body(),
            (json{{"plan", "six_position"}, {"dut", "SN-77"}, {"label", "lot 3"}}));
}

TEST_P(StandctlOnBoth, CalibrateSendsAPlanFileInline) {
  TestServer s(GetParam());
  const auto plan = s.dir() / "mine.toml";
  std::ofstream(plan) << "name = \"mine\"\nsettle_s = 1.5\ndwell_s = 4\n"
                         "[limits]\naccelerometer = {bias = 0.02}\n"
                         "[[step]]\nangles_deg = {outer = 0.0, inner = 90.0}\n"
                         "[[step]]\nprompt = \"Turn the IMU\"\n";
  const auto r = standctl(s, api(s, {"calibrate", "--plan", plan.string()}));
  ASSERT_EQ(r.code, 0) << r.err;
  const auto body = s.backend().last_body();
  ASSERT_TRUE(body["plan"].is_object()) << body;
  EXPECT_EQ(body["plan"]["name"], "mine");
  EXPECT_DOUBLE_EQ(body["plan"]["settle_s"].get<double>(), 1.5);
  EXPECT_EQ(body["plan"]["limits"]["accelerometer"]["bias"], 0.02);
  ASSERT_EQ(body["plan"]["step"].size(), 2u);
  EXPECT_EQ(body["plan"]["step"][0]["angles_deg"]["inner"], 90.0);
  EXPECT_EQ(body["plan"]["step"][1]["prompt"], "Turn the IMU");
  EXPECT_FALSE(body.contains("dut"));
}

TEST_P(StandctlOnBoth, CalibrateWithABrokenPlanFileIsALocatedError) {
  TestServer s(GetParam());
  const auto plan = s.dir() / "broken.toml";
  std::ofstream(plan) << "name = \"b\"\n[[step]]\nangles_deg = {outer = }\n";
  const auto r = standctl(s, api(s, {"calibrate", "--plan", plan.string()}));
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find(plan.string() + ":3:"), std::string::npos) << r.err;
  EXPECT_TRUE(s.backend().calls().empty());
}

TEST_P(StandctlOnBoth, CalibrateWaitFollowsTheEventsToTheEnd) {
  TestServer s(GetParam());
  s.backend().set_reply("create_session",
                        daemon::ApiReply::json(201, session_view("s-0001", "queued", 0, 3)));
  s.backend().set_reply("get_session",
                        daemon::ApiReply::json(200, session_view("s-0001", "done", 3, 3, "pass")));
  std::thread feeder([&] {
    if (!s.backend().wait_subscribers(1)) return;
    s.backend().emit("s-0001", "step", session_view("s-0001", "moving", 1, 3));
    s.backend().emit("s-0001", "step", session_view("s-0001", "acquiring", 2, 3));
    s.backend().emit("s-0001", "state", session_view("s-0001", "solving", 3, 3));
    s.backend().emit("s-0001", "end", session_view("s-0001", "done", 3, 3, "pass"));
  });
  const auto r = standctl(s, api(s, {"calibrate", "--plan", "quick", "--wait"}));
  feeder.join();
  ASSERT_EQ(r.code, 0) << r.err << r.out;
  // stdout is a file here, so plain lines (no bar), in event order.
  const std::vector<std::string> lines{"session s-0001: step 0/0 moving",
                                       "session s-0001: step 1/3 moving, ETA 12s",
                                       "session s-0001: step 2/3 acquiring, ETA 12s",
                                       "session s-0001: step 3/3 solving, ETA 12s",
                                       "session s-0001: step 3/3 done",
                                       "session s-0001 done (pass)"};
  std::size_t at = 0;
  for (const auto& l : lines) {
    const auto found = r.out.find(l, at);
    ASSERT_NE(found, std::string::npos) << "missing or out of order: '" << l << "' in\n" << r.out;
    at = found + l.size();
  }
  EXPECT_EQ(r.out.find('\r'), std::string::npos) << "a progress bar on a non-terminal";
}

TEST_P(StandctlOnBoth, CalibrateWaitDrawsABarOnATerminal) {
  TestServer s(GetParam());
  s.backend().set_reply("create_session",
                        daemon::ApiReply::json(201, session_view("s-0003", "queued", 0, 4)));
  s.backend().set_reply("get_session",
                        daemon::ApiReply::json(200, session_view("s-0003", "done", 4, 4, "pass")));
  std::thread feeder([&] {
    if (!s.backend().wait_subscribers(1)) return;
    s.backend().emit("s-0003", "step", session_view("s-0003", "settling", 2, 4));
    s.backend().emit("s-0003", "end", session_view("s-0003", "done", 4, 4, "pass"));
  });
  // util-linux `script` gives standctl a pseudo-terminal as stdout.
  std::string inner = shell_quote(kStandctl);
  for (const auto& a : api(s, {"calibrate", "--plan", "quick", "--wait"}))
    inner += " " + shell_quote(a);
  const auto r = standctl_via(s, "script -qec " + shell_quote(inner) + " /dev/null");
  feeder.join();
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("\r\x1b[K[###############---------------]  2/4  settling  ETA 12s"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("[##############################]  4/4  done"), std::string::npos) << r.out;
}

TEST_P(StandctlOnBoth, CalibrateWaitExitsFourWhenTheSessionFails) {
  TestServer s(GetParam());
  s.backend().set_reply("create_session",
                        daemon::ApiReply::json(201, session_view("s-0002", "queued", 0, 3)));
  auto failed = session_view("s-0002", "failed", 1, 3, "error");
  failed["error"] = "table fault on axis outer";
  s.backend().set_reply("get_session", daemon::ApiReply::json(200, failed));
  std::thread feeder([&] {
    if (!s.backend().wait_subscribers(1)) return;
    s.backend().emit("s-0002", "end", failed);
  });
  const auto r = standctl(s, api(s, {"--json", "calibrate", "--plan", "quick", "--wait"}));
  feeder.join();
  EXPECT_EQ(r.code, 4);  // failed (docs/operations.md, exit codes)
  EXPECT_NE(r.err.find("ended failed: table fault on axis outer"), std::string::npos) << r.err;
  // --json: the created session, the events as JSON lines, the final view.
  std::vector<json> docs;
  std::istringstream lines(r.out);
  for (std::string l; std::getline(lines, l);) docs.push_back(json::parse(l));
  ASSERT_GE(docs.size(), 3u) << r.out;
  EXPECT_EQ(docs.front()["id"], "s-0002");
  EXPECT_EQ(docs[1]["event"], "state");
  EXPECT_EQ(docs.back()["state"], "failed");
}

TEST_P(StandctlOnBoth, SessionsShowAndActions) {
  TestServer s(GetParam());
  s.backend().set_reply(
      "list_sessions",
      daemon::ApiReply::json(
          200, {{"sessions", json::array({session_view("s-0001", "done", 6, 6, "pass"),
                                          session_view("s-0002", "moving", 2, 6)})}}));
  auto r = standctl(s, api(s, {"sessions"}));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("ID"), std::string::npos);
  EXPECT_NE(r.out.find("s-0002  moving  2/6"), std::string::npos) << r.out;
  r = standctl(s, api(s, {"sessions", "--json"}));
  EXPECT_EQ(json::parse(r.out)["sessions"].size(), 2u);
  r = standctl(s, api(s, {"show", "s-0002"}));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("state"), std::string::npos);
  for (const char* action : {"abort", "resume", "confirm"}) {
    r = standctl(s, api(s, {action, "s-0002"}));
    EXPECT_EQ(r.code, 0) << action << ": " << r.err;
  }
  const std::vector<std::string> expected{"list_sessions", "list_sessions", "get_session s-0002",
                                          "abort s-0002",  "resume s-0002", "confirm s-0002"};
  EXPECT_EQ(s.backend().calls(), expected);
}

TEST_P(StandctlOnBoth, ResetSaysWhatClearedAndExitsOneWhenAFaultStays) {
  TestServer s(GetParam());
  auto r = standctl(s, api(s, {"reset"}));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("reset: cleared outer"), std::string::npos) << r.out;
  s.backend().set_reply(
      "stand_reset",
      daemon::ApiReply::json(
          409,
          {{"cleared", json::array()},
           {"still_faulted", json::array({{{"axis", "inner"}, {"reason", "no command.reset"}}})}}));
  r = standctl(s, api(s, {"reset"}));
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.out.find("still faulted: inner: no command.reset"), std::string::npos) << r.out;
  s.backend().set_reply("stand_reset", daemon::ApiReply::error(409, "a session is running"));
  r = standctl(s, api(s, {"reset"}));
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("HTTP 409: a session is running"), std::string::npos) << r.err;
}

TEST_P(StandctlOnBoth, StatusShowsADegradedStand) {
  TestServer s(GetParam());
  s.backend().set_reply(
      "health",
      daemon::ApiReply::json(503, {{"status", "degraded"},
                                   {"version", "0.1.0"},
                                   {"problems", json::array({"axis outer: fault latched"})}}));
  const auto r = standctl(s, api(s, {"status"}));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("degraded"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("problem: axis outer: fault latched"), std::string::npos) << r.out;
}

TEST_P(StandctlOnBoth, ErrorRepliesExitOneWithTheMessage) {
  TestServer s(GetParam());
  s.backend().set_reply("resume",
                        daemon::ApiReply::error(409, "session s-1 is done, not interrupted"));
  auto r = standctl(s, api(s, {"resume", "s-1"}));
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("HTTP 409: session s-1 is done, not interrupted"), std::string::npos)
      << r.err;
  s.backend().set_reply("create_session",
                        daemon::ApiReply::error(422, "plan leaves gyroscope rank 7"));
  r = standctl(s, api(s, {"calibrate", "--plan", "rate"}));
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("HTTP 422: plan leaves gyroscope rank 7"), std::string::npos) << r.err;
}

json result_doc() {
  json tri{{"bias", {0.01, -0.03, 0.001}},
           {"scale_error", {0.001, 0.002, -0.003}},
           {"nonorthogonality", {{"xy", 0.0001}, {"xz", nullptr}, {"yz", -0.0002}}},
           {"sigma",
            {{"bias", {1e-4, 1e-4, 1e-4}},
             {"scale_error", {1e-5, 1e-5, 1e-5}},
             {"nonorthogonality", {{"xy", 1e-5}, {"xz", nullptr}, {"yz", 1e-5}}}}},
           {"rank", 8},
           {"condition_number", 12.5},
           {"residual_rms", 0.002},
           {"unobservable", {"nonorthogonality.xz"}}};
  json params = json::array();
  params.push_back({{"triad", "accelerometer"},
                    {"parameter", "bias.x"},
                    {"limit", 0.02},
                    {"value", 0.01},
                    {"sigma", 1e-4},
                    {"pass", true}});
  params.push_back({{"triad", "accelerometer"},
                    {"parameter", "bias.y"},
                    {"limit", 0.02},
                    {"value", -0.03},
                    {"sigma", 1e-4},
                    {"pass", false}});
  params.push_back({{"triad", "accelerometer"},
                    {"parameter", "nonorthogonality.xz"},
                    {"limit", 0.005},
                    {"value", nullptr},
                    {"sigma", nullptr},
                    {"pass", false}});
  return {{"method", "nonlinear"},
          {"angles", "encoder"},
          {"accelerometer", tri},
          {"gyroscope", {{"identifiable", false}, {"reason", "no rate steps"}}},
          {"record",
           {{"id", "s-9"},
            {"dut", "SN<&>\"9"},
            {"station", "stand-1"},
            {"plan", "quick"},
            {"outcome", "fail"},
            {"reason", "accelerometer.bias.y outside its limit"},
            {"ended", "2026-12-12T11:00:00Z"},
            {"parameters", params}}}};
}

// Counts of the JUnit file as Python's xml.etree sees them.
json parse_junit(const std::filesystem::path& file) {
  const std::string script =
      "import json, sys, xml.etree.ElementTree as ET\n"
      "root = ET.parse(sys.argv[1]).getroot()\n"
      "cases = root.findall('./testsuite/testcase')\n"
      "print(json.dumps({'root': root.tag, 'tests': int(root.get('tests')), 'failures': "
      "int(root.get('failures')),\n"
      "  'errors': int(root.get('errors')), 'cases': [c.get('classname') + '/' + c.get('name') for "
      "c in cases],\n"
      "  'failed': [c.get('name') + ':' + c.find('failure').get('type') for c in cases if "
      "c.find('failure') is not None],\n"
      "  'errored': [c.get('name') for c in cases if c.find('error') is not None],\n"
      "  'props': {p.get('name'): p.get('value') for p in "
      "root.findall('./testsuite/properties/property')}}))\n";
  const auto py = file.parent_path() / "junit_check.py";
  std::ofstream(py) << script;
  const std::string cmd =
      "/usr/bin/python3 " + shell_quote(py.string()) + " " + shell_quote(file.string());
  FILE* pipe = ::popen(cmd.c_str(), "r");
  std::string out;
  char buf[512];
  while (const auto n = std::fread(buf, 1, sizeof buf, pipe)) out.append(buf, n);
  const int status = ::pclose(pipe);
  if (status != 0) return json{{"python_failed", out}};
  return json::parse(out);
}

TEST_P(StandctlOnBoth, ResultTableAndJunit) {
  TestServer s(GetParam());
  s.backend().set_reply("result", daemon::ApiReply::json(200, result_doc()));
  const auto junit = s.dir() / "report.xml";
  auto r = standctl(s, api(s, {"result", "s-9", "--junit", junit.string()}));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("outcome fail"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("accelerometer.bias.y"), std::string::npos);
  EXPECT_NE(r.out.find("FAIL"), std::string::npos);
  const auto gyro_at = r.out.find("\ngyroscope:") + 1;
  const auto gyro_line = r.out.substr(gyro_at, r.out.find('\n', gyro_at) - gyro_at);
  EXPECT_NE(gyro_line.find("not identifiable"), std::string::npos) << r.out;
  EXPECT_NE(gyro_line.find("no rate steps"), std::string::npos) << r.out;
  const auto j = parse_junit(junit);
  ASSERT_FALSE(j.contains("python_failed")) << j;
  EXPECT_EQ(j["root"], "testsuites");
  EXPECT_EQ(j["tests"], 3);
  EXPECT_EQ(j["failures"], 2);
  EXPECT_EQ(j["errors"], 0);
  EXPECT_EQ(j["cases"], (json{"calstand.accelerometer/bias.x", "calstand.accelerometer/bias.y",
                              "calstand.accelerometer/nonorthogonality.xz"}));
  EXPECT_EQ(j["failed"], (json{"bias.y:limit", "nonorthogonality.xz:unobservable"}));
  EXPECT_EQ(j["props"]["dut"], "SN<&>\"9");  // escaped on write, restored by the parser
  r = standctl(s, api(s, {"--json", "result", "s-9"}));
  ASSERT_EQ(r.code, 0);
  EXPECT_EQ(json::parse(r.out), result_doc());
}

TEST_P(StandctlOnBoth, ResultOfASessionWithoutOneStillWritesJunit) {
  TestServer s(GetParam());
  s.backend().set_reply("result",
                        daemon::ApiReply::error(409, "session s-3 has no result (state failed)"));
  const auto junit = s.dir() / "report.xml";
  const auto r = standctl(s, api(s, {"result", "s-3", "--junit", junit.string()}));
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("HTTP 409"), std::string::npos);
  const auto j = parse_junit(junit);
  ASSERT_FALSE(j.contains("python_failed")) << j;
  EXPECT_EQ(j["tests"], 1);
  EXPECT_EQ(j["errors"], 1);
  EXPECT_EQ(j["errored"], json{"result"});
}

TEST(Standctl, JunitWithoutLimitsJudgesTheOutcome) {
  const auto dir = make_temp_dir();
  json doc = result_doc();
  doc["record"]["parameters"] = json::array();
  doc["record"]["outcome"] = "pass";
  std::ofstream(dir / "a.xml") << standctl::junit_from_result("s-1", doc);
  auto j = parse_junit(dir / "a.xml");
  EXPECT_EQ(j["tests"], 1);
  EXPECT_EQ(j["failures"], 0);
  EXPECT_EQ(j["cases"], json{"calstand.session/outcome"});
  doc["record"]["outcome"] = "aborted";
  std::ofstream(dir / "b.xml") << standctl::junit_from_result("s-1", doc);
  j = parse_junit(dir / "b.xml");
  EXPECT_EQ(j["failures"], 1);
  std::filesystem::remove_all(dir);
}

TEST(Standctl, TokenIsRequiredOnTcpAndReadFromTheFile) {
  TestServer s("tcp", std::string("the-token"));
  auto r = standctl(s, {"--api", s.endpoint(), "sessions"});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("HTTP 401"), std::string::npos) << r.err;
  r = standctl(s,
               {"--api", s.endpoint(), "--token-file", (s.dir() / "missing").string(), "sessions"});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("cannot read token file"), std::string::npos) << r.err;
  // STANDD_API and STANDD_TOKEN_FILE as defaults.
  std::ofstream(s.dir() / "tok") << "the-token\n";
  r = standctl(s, {"sessions"},
               "STANDD_API=" + s.endpoint() + " STANDD_TOKEN_FILE=" + (s.dir() / "tok").string());
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(s.backend().calls(), std::vector<std::string>{"list_sessions"});
}

TEST(Standctl, TokenFileWithBlanksAndTabsAroundTheTokenWorks) {
  TestServer s("tcp", std::string("the-token"));
  const auto tok = s.dir() / "tok";
  // Blanks, tabs, a vertical tab, a form feed and CRLF around the token: all of it trimmed,
  // exactly as standd trims it (one reader, common/token_file.hpp).
  std::ofstream(tok) << " \t\v the-token \t\f\r\n\n";
  std::filesystem::permissions(
      tok, std::filesystem::perms::owner_read | std::filesystem::perms::owner_write);
  auto r = standctl(s, {"--api", s.endpoint(), "--token-file", tok.string(), "sessions"});
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  EXPECT_EQ(s.backend().calls(), std::vector<std::string>{"list_sessions"});
  // Readable by others: standctl uses it but says so (standd refuses such a file).
  std::filesystem::permissions(tok, std::filesystem::perms::others_read,
                               std::filesystem::perm_options::add);
  r = standctl(s, {"--api", s.endpoint(), "--token-file", tok.string(), "sessions"});
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("warning: token file " + tok.string() + " has mode 0604"), std::string::npos)
      << r.err;
  // A blank inside the token is an error, not a silent 401.
  std::ofstream(tok) << "the token\n";
  r = standctl(s, {"--api", s.endpoint(), "--token-file", tok.string(), "sessions"});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("contains whitespace"), std::string::npos) << r.err;
}

// What a terminal would act on: ESC, BEL, CSI as one C1 byte (U+009B), DEL.
bool has_control(const std::string& text) {
  return text.find('\x1b') != std::string::npos || text.find('\x07') != std::string::npos ||
         text.find("\xc2\x9b") != std::string::npos || text.find('\x7f') != std::string::npos;
}

TEST_P(StandctlOnBoth, EverythingPrintedFromTheDaemonIsTerminalSafe) {
  TestServer s(GetParam());
  json view = session_view("s-1", "waiting", 1, 4);
  view["label"] = "\x1b]0;owned\x07L\x1b[2J";
  view["prompt"] =
      "turn it \x1b[31mnow\xc2\x9b"
      "1m";
  view["error"] = "del\x7f";
  s.backend().set_reply("get_session", daemon::ApiReply::json(200, view));
  s.backend().set_reply("list_sessions",
                        daemon::ApiReply::json(200, {{"sessions", json::array({view})}}));
  s.backend().set_reply("abort", daemon::ApiReply::error(409, "busy \x1b[H\x1b[2J"));
  for (const std::vector<std::string>& cmd :
       {std::vector<std::string>{"show", "s-1"}, {"sessions"}}) {
    const auto r = standctl(s, api(s, cmd));
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_FALSE(has_control(r.out)) << cmd[0] << ": " << json(r.out).dump();
  }
  const auto shown = standctl(s, api(s, {"show", "s-1"}));
  EXPECT_NE(shown.out.find("?]0;owned?L?[2J"), std::string::npos) << shown.out;  // shown as text
  // --json: the daemon's strings unchanged for a JSON reader, no control byte raw.
  const auto j = standctl(s, api(s, {"--json", "show", "s-1"}));
  ASSERT_EQ(j.code, 0) << j.err;
  EXPECT_FALSE(has_control(j.out)) << json(j.out).dump();
  EXPECT_EQ(json::parse(j.out)["prompt"], view["prompt"]);
  EXPECT_EQ(json::parse(j.out)["label"], view["label"]);
  // Error messages too.
  const auto e = standctl(s, api(s, {"abort", "s-1"}));
  EXPECT_EQ(e.code, 1);
  EXPECT_FALSE(has_control(e.err)) << json(e.err).dump();
  EXPECT_NE(e.err.find("HTTP 409: busy ?[H?[2J"), std::string::npos) << e.err;
}

TEST_P(StandctlOnBoth, ADamagedSessionIsListedAsDamaged) {
  TestServer s(GetParam());
  json view = session_view("s-7", "failed", 2, 6);
  view["damaged"] = "record.json: reason is a number, expected a string";
  s.backend().set_reply("list_sessions",
                        daemon::ApiReply::json(200, {{"sessions", json::array({view})}}));
  s.backend().set_reply("get_session", daemon::ApiReply::json(200, view));
  auto r = standctl(s, api(s, {"sessions"}));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("damaged"), std::string::npos) << r.out;
  r = standctl(s, api(s, {"show", "s-7"}));
  EXPECT_NE(r.out.find("record.json: reason is a number"), std::string::npos) << r.out;
}

// The stream reader of calibrate --wait / watch: each event must come out of the very feed()
// that completes it (never held back for a buffer to fill, which made events arrive in bursts
// seconds apart), whatever the sizes of the reads; one larger than the reader's 4 KiB chunk too.
TEST(EventStreamDecoder, EachEventComesOutWhenItsLastByteArrives) {
  std::string wire =
      "HTTP/1.1 200 OK\r\nServer: standd\r\nContent-Type: text/event-stream\r\n"
      "Connection: close\r\n\r\n: keepalive\n\n";
  std::vector<std::size_t> ends;  // the offset just past each event's blank line
  const std::vector<json> datas{{{"state", "moving"}, {"step", 0}},
                                {{"state", "waiting"}, {"prompt", std::string(10000, 'p')}},
                                {{"state", "done"}}};
  for (std::size_t i = 0; i < datas.size(); ++i) {
    wire += http::format_sse_event(7 + i, i + 1 == datas.size() ? "end" : "state", datas[i]);
    ends.push_back(wire.size());
    wire += ": keepalive\n\n";
  }
  for (const std::size_t split : {1u, 2u, 3u, 7u, 100u, 4096u, 5000u, 100000u}) {
    standctl::EventStreamDecoder d;
    std::vector<http::SseEvent> got;
    for (std::size_t i = 0; i < wire.size(); i += split) {
      const std::size_t end = std::min(wire.size(), i + split);
      auto events = d.feed(std::string_view(wire).substr(i, end - i));
      ASSERT_TRUE(events) << events.error().message;
      std::size_t expected = 0;
      for (const std::size_t e : ends) expected += e > i && e <= end ? 1 : 0;
      ASSERT_EQ(events->size(), expected) << "split " << split << " at " << i;
      for (auto& e : *events) got.push_back(std::move(e));
    }
    EXPECT_TRUE(d.header_done());
    EXPECT_EQ(d.status(), 200);
    EXPECT_TRUE(d.finish());
    ASSERT_EQ(got.size(), datas.size()) << split;
    for (std::size_t i = 0; i < datas.size(); ++i) {
      EXPECT_EQ(json::parse(got[i].data), datas[i]) << split;
      EXPECT_EQ(got[i].id, std::to_string(7 + i));
    }
    EXPECT_EQ(got.back().event, "end");
    EXPECT_EQ(d.last_event_id(), "9");
  }
}

TEST(EventStreamDecoder, AnErrorReplyIsKeptWholeAndGarbageIsAnError) {
  const std::string body = R"({"error":"no session nope"})";
  const std::string reply =
      "HTTP/1.1 404 Not Found\r\nContent-Type: application/json\r\n"
      "Content-Length: " +
      std::to_string(body.size()) + "\r\n\r\n" + body;
  standctl::EventStreamDecoder d;
  for (const char ch : reply) {
    auto events = d.feed(std::string_view(&ch, 1));
    ASSERT_TRUE(events) << events.error().message;
    EXPECT_TRUE(events->empty());
  }
  EXPECT_EQ(d.status(), 404);
  EXPECT_TRUE(d.finished_reply());
  EXPECT_EQ(d.body(), body);
  standctl::EventStreamDecoder bad;
  EXPECT_FALSE(bad.feed("SSH-2.0-OpenSSH_9.6\r\n\r\n"));
}

// A stand-in for standd on a Unix socket that answers each request by a script (the request's
// text in, the whole reply out, then close): for the cases the real server never produces on
// demand, like an event stream that drops.
class ScriptedServer {
 public:
  using Script = std::function<std::string(const std::string& request)>;
  explicit ScriptedServer(Script script)
      : dir_(make_temp_dir()),
        acceptor_(io_, boost::asio::local::stream_protocol::endpoint((dir_ / "api.sock").string())),
        script_(std::move(script)),
        thread_([this] { serve(); }) {}
  ~ScriptedServer() {
    stop_ = true;
    boost::system::error_code ec;
    boost::asio::local::stream_protocol::socket poke(io_);
    poke.connect(acceptor_.local_endpoint(), ec);  // wakes accept()
    thread_.join();
    std::error_code fs_ec;
    std::filesystem::remove_all(dir_, fs_ec);
  }
  std::string endpoint() const { return "unix:" + (dir_ / "api.sock").string(); }
  std::vector<std::string> requests() {
    std::lock_guard lock(m_);
    return requests_;
  }

 private:
  void serve() {
    while (!stop_) {
      boost::asio::local::stream_protocol::socket sock(io_);
      boost::system::error_code ec;
      acceptor_.accept(sock, ec);
      if (ec || stop_) return;
      std::string request;
      char buf[1024];
      while (request.find("\r\n\r\n") == std::string::npos) {
        const std::size_t n = sock.read_some(boost::asio::buffer(buf), ec);
        if (ec) break;
        request.append(buf, n);
      }
      {
        std::lock_guard lock(m_);
        requests_.push_back(request);
      }
      boost::asio::write(sock, boost::asio::buffer(script_(request)), ec);
      sock.shutdown(boost::asio::socket_base::shutdown_both, ec);
    }
  }
  std::filesystem::path dir_;
  boost::asio::io_context io_;
  boost::asio::local::stream_protocol::acceptor acceptor_;
  Script script_;
  std::mutex m_;
  std::vector<std::string> requests_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

std::string json_reply(const json& j) {
  const std::string body = j.dump();
  return "HTTP/1.1 200 OK\r\nContent-Type: application/json\r\nContent-Length: " +
         std::to_string(body.size()) + "\r\nConnection: close\r\n\r\n" + body;
}

std::string stream_reply(const std::string& events) {
  return "HTTP/1.1 200 OK\r\nContent-Type: text/event-stream\r\nConnection: close\r\n\r\n" + events;
}

// The stream drops twice mid-session: standctl reconnects on its own, with the id of the last
// event it got, and follows to the end; nothing is shown twice.
TEST(Standctl, WatchReconnectsWithLastEventIdWhenTheStreamDrops) {
  int streams = 0;
  ScriptedServer server([&](const std::string& req) {
    if (req.starts_with("GET /v1/sessions/s-r/events")) {
      switch (++streams) {
        case 1:
          return stream_reply(
              http::format_sse_event(3, "state", session_view("s-r", "moving", 1, 4)) +
              http::format_sse_event(4, "step", session_view("s-r", "settling", 2, 4)));
        case 2:
          return stream_reply("id: 5\nevent: step\ndata: {\"cut\":");  // torn event, then close
        default:
          return stream_reply(
              http::format_sse_event(5, "step", session_view("s-r", "moving", 3, 4)) +
              http::format_sse_event(6, "end", session_view("s-r", "done", 4, 4, "pass")));
      }
    }
    return json_reply(streams >= 3 ? session_view("s-r", "done", 4, 4, "pass")
                                   : session_view("s-r", "moving", 1, 4));
  });
  TestServer unused("unix");  // only for its temp dir and the runner below
  const auto r = standctl(unused, {"--api", server.endpoint(), "watch", "s-r"});
  EXPECT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("session s-r done (pass)"), std::string::npos) << r.out;
  EXPECT_NE(r.err.find("reconnecting"), std::string::npos) << r.err;
  const auto requests = server.requests();
  std::vector<std::string> streams_asked;
  for (const auto& q : requests) {
    if (!q.starts_with("GET /v1/sessions/s-r/events")) continue;
    const auto at = q.find("Last-Event-ID: ");
    streams_asked.push_back(
        at == std::string::npos ? "-" : q.substr(at + 15, q.find('\r', at) - at - 15));
  }
  // The torn event 5 was not received: the third connection asks again after 4.
  EXPECT_EQ(streams_asked, (std::vector<std::string>{"-", "4", "4"}));
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 5) << r.out;  // 4 progress lines + end
}

// watch on a finished session: how it ended, at once, and its exit code (docs/operations.md).
TEST(Standctl, WatchOfAFinishedSessionExitsWithItsEndCode) {
  const std::vector<std::pair<json, int>> cases{{session_view("s-f", "done", 4, 4, "pass"), 0},
                                                {session_view("s-f", "done", 4, 4, "fail"), 3},
                                                {session_view("s-f", "failed", 2, 4), 4},
                                                {session_view("s-f", "aborted", 2, 4), 5},
                                                {session_view("s-f", "interrupted", 2, 4), 6}};
  for (const auto& [view, code] : cases) {
    ScriptedServer server([&](const std::string&) { return json_reply(view); });
    TestServer unused("unix");
    const auto r = standctl(unused, {"--api", server.endpoint(), "watch", "s-f"});
    EXPECT_EQ(r.code, code) << view.dump() << r.err;
    EXPECT_NE(r.out.find("session s-f " + view["state"].get<std::string>()), std::string::npos)
        << r.out;
    EXPECT_EQ(server.requests().size(), 1u) << "a finished session needs no event stream";
  }
}

TEST(Standctl, UsageErrorsExitTwoAndConnectionFailuresOne) {
  TestServer s("unix");
  for (const std::vector<std::string>& args : {std::vector<std::string>{},
                                               {"frobnicate"},
                                               {"show"},
                                               {"calibrate"},
                                               {"sessions", "--bogus"},
                                               {"--api", "http://x", "sessions"}}) {
    const auto r = standctl(s, args);
    std::string joined;
    for (const auto& a : args) joined += a + " ";
    EXPECT_EQ(r.code, 2) << joined << ": " << r.err;
  }
  const auto r = standctl(s, {"--api", "unix:" + (s.dir() / "nobody.sock").string(), "status"});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("cannot connect"), std::string::npos) << r.err;
  EXPECT_TRUE(s.backend().calls().empty());
}

TEST(Standctl, PortsListsAsTableAndJson) {
  TestServer s("unix");
  auto r = standctl(s, {"ports"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(r.out.starts_with("PORT") || r.out == "no serial ports\n") << r.out;
  r = standctl(s, {"ports", "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(json::parse(r.out).is_array());
}

TEST(Standctl, ProgressAndTableFormatting) {
  standctl::Progress p;
  p.state = "settling";
  p.step = 3;
  p.steps = 12;
  p.eta_s = 133;
  EXPECT_EQ(standctl::progress_bar(p, 12), "[###---------]  3/12  settling  ETA 2m13s");
  EXPECT_EQ(standctl::progress_line("s-1", p), "session s-1: step 3/12 settling, ETA 2m13s");
  p.steps = 0;  // no division by zero
  EXPECT_EQ(standctl::progress_bar(p, 4), "[----]  3/0  settling  ETA 2m13s");
  EXPECT_EQ(standctl::format_duration(3725), "1h02m");
  EXPECT_EQ(standctl::format_duration(42.4), "42s");
  standctl::TextTable t({"A", "LONGER"});
  t.add({"σ_x", "1"});
  t.add({"abcdef", "22"});
  EXPECT_EQ(t.str(), "A       LONGER\nσ_x     1\nabcdef  22\n");
}

}  // namespace
}  // namespace calstand::test
