// standctl's output beyond test_standctl.cpp (issue 12): `standctl plans` and `plans NAME`
// against the fake backend, an unknown subcommand named, and the text of `standctl result`
// and of the live lines as pure functions: units on every number, a triad the session did not
// calibrate as one line, each unobservable combination on a line of its own, a live line
// printed only when it changed.

#include <gtest/gtest.h>
#include <sys/wait.h>

#include "test_server.hpp"
#include "tools/standctl/plan_text.hpp"
#include "tools/standctl/progress.hpp"
#include "tools/standctl/result_text.hpp"

namespace calstand::test {
namespace {

using nlohmann::json;

struct StandctlRun {
  int code = -1;
  std::string out, err;
};

StandctlRun run_standctl(const TestServer& s, const std::vector<std::string>& args) {
  const auto out = s.dir() / "out.txt";
  const auto err = s.dir() / "err.txt";
  std::string cmd = "env -u STANDD_TOKEN_FILE -u STANDD_API " +
                    shell_quote(std::string(CALSTAND_BINARY_DIR) + "/tools/standctl/standctl");
  for (const auto& a : args) cmd += " " + shell_quote(a);
  cmd += " >" + shell_quote(out.string()) + " 2>" + shell_quote(err.string()) + " </dev/null";
  const int status = std::system(cmd.c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, read_file(out), read_file(err)};
}

size_t count(const std::string& text, const std::string& what) {
  size_t n = 0;
  for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

TEST(StandctlCommands, AnUnknownSubcommandIsNamed) {
  TestServer s("unix");
  const StandctlRun r = run_standctl(s, {"--api", s.endpoint(), "frobnicate"});
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "standctl: unknown command 'frobnicate' (see standctl --help)\n");
  const StandctlRun after_json =
      run_standctl(s, {"--json", "--token-file", "/nonexistent", "frob"});
  EXPECT_EQ(after_json.code, 2);
  EXPECT_NE(after_json.err.find("'frob'"), std::string::npos) << after_json.err;
  EXPECT_TRUE(s.backend().calls().empty());
  // A known command is not caught by it.
  EXPECT_EQ(run_standctl(s, {"--api", s.endpoint(), "sessions"}).code, 0);
}

json plan_listing() {
  json good = {{"name", "demo"},
               {"description", "quick demo"},
               {"source", "/usr/share/standd/plans/demo.toml"},
               {"steps", 24},
               {"duration_s", 96.0},
               {"triads", {"accelerometer", "gyroscope"}},
               {"observability",
                {{"accelerometer", {{"rank", 9}, {"unobservable", json::array()}}},
                 {"gyroscope", {{"rank", 9}, {"unobservable", json::array()}}}}}};
  json six = good;
  six["name"] = "six-position";
  six["steps"] = 6;
  six["triads"] = {"accelerometer"};
  six["observability"]["accelerometer"] = {
      {"rank", 6},
      {"unobservable", {"nonorthogonality.xy", "nonorthogonality.xz", "nonorthogonality.yz"}}};
  six["observability"].erase("gyroscope");
  json broken = {{"name", "broken"},
                 {"source", "/etc/standd/plans/broken.toml"},
                 {"error", "/etc/standd/plans/broken.toml:3: step[0].angles_deg.outer: number"}};
  return {{"plans", {broken, good, six}}};
}

TEST(StandctlCommands, PlansListsOneLineAPlan) {
  TestServer s("unix");
  s.backend().set_reply("list_plans", daemon::ApiReply::json(200, plan_listing()));
  const StandctlRun r = run_standctl(s, {"--api", s.endpoint(), "plans"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(count(r.out, "\n"), 4u) << r.out;  // header + 3 plans
  EXPECT_NE(r.out.find("broken"), std::string::npos);
  EXPECT_NE(r.out.find("error: /etc/standd/plans/broken.toml:3:"), std::string::npos) << r.out;
  const auto six_at = r.out.find("six-position");
  const std::string six_line = r.out.substr(six_at, r.out.find('\n', six_at) - six_at);
  EXPECT_NE(six_line.find("accelerometer rank 6: nonorthogonality.xy"), std::string::npos)
      << six_line;
  const auto demo_at = r.out.find("demo");
  const std::string demo_line = r.out.substr(demo_at, r.out.find('\n', demo_at) - demo_at);
  EXPECT_NE(demo_line.find("1m36s"), std::string::npos) << demo_line;
  EXPECT_NE(demo_line.find("accelerometer,gyroscope"), std::string::npos) << demo_line;

  const StandctlRun j = run_standctl(s, {"--api", s.endpoint(), "--json", "plans"});
  ASSERT_EQ(j.code, 0);
  EXPECT_EQ(json::parse(j.out), plan_listing());
}

TEST(StandctlCommands, PlansNameShowsThePlannedSteps) {
  TestServer s("unix");
  json plan = plan_listing()["plans"][1];
  plan["positions"] = {{{"step", 1},
                        {"kind", "static"},
                        {"angles_deg", {{"outer", 270.0}, {"inner", 30.0}}},
                        {"target_deg", {{"outer", -90.0}, {"inner", 30.0}}},
                        {"duration_s", 4.5}},
                       {{"step", 2},
                        {"kind", "rate"},
                        {"angles_deg", {{"inner", 30.0}}},
                        {"target_deg", {{"outer", nullptr}, {"inner", 30.0}}},
                        {"rate_axis", "outer"},
                        {"rate_dps", 120.0},
                        {"revolutions", 1},
                        {"duration_s", 6.0}}};
  s.backend().set_reply("get_plan", daemon::ApiReply::json(200, plan));
  const StandctlRun r = run_standctl(s, {"--api", s.endpoint(), "plans", "demo"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("outer -90.000°"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("outer 270.000°"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("outer stays"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("outer at 120 °/s, 1 rev"), std::string::npos) << r.out;
  EXPECT_EQ(s.backend().calls().back(), "get_plan demo");
  s.backend().set_reply("get_plan", daemon::ApiReply::error(404, "plan: no plan named nope"));
  const StandctlRun missing = run_standctl(s, {"--api", s.endpoint(), "plans", "nope"});
  EXPECT_EQ(missing.code, 1);
  EXPECT_NE(missing.err.find("no plan named nope"), std::string::npos) << missing.err;
}

json calibrated_triad() {
  return {{"bias", {0.01, -0.03, 0.001}},
          {"scale_error", {0.001, 0.002, -0.003}},
          {"nonorthogonality", {{"xy", 0.0001}, {"xz", nullptr}, {"yz", -0.0002}}},
          {"sigma",
           {{"bias", {1e-4, 1e-4, 1e-4}},
            {"scale_error", {1e-5, 1e-5, 1e-5}},
            {"nonorthogonality", {{"xy", 1e-5}, {"xz", nullptr}, {"yz", 1e-5}}}}},
          {"rank", 8},
          {"condition_number", 12.5},
          {"residual_rms", 0.002},
          {"unobservable",
           {"nonorthogonality.xz", "scale_error.x - scale_error.y + nonorthogonality.xy",
            "scale_error.z - nonorthogonality.yz"}}};
}

std::string line_with(const std::string& text, const std::string& what) {
  const auto at = text.find(what);
  if (at == std::string::npos) return "";
  const auto start = text.rfind('\n', at) == std::string::npos ? 0 : text.rfind('\n', at) + 1;
  return text.substr(start, text.find('\n', at) - start);
}

TEST(StandctlResultText, UnitsOnEveryNumber) {
  json doc = {
      {"method", "nonlinear"}, {"angles", "encoder"}, {"accelerometer", calibrated_triad()}};
  doc["gyroscope"] = calibrated_triad();
  doc["record"] = {{"outcome", "pass"},
                   {"parameters",
                    {{{"triad", "accelerometer"},
                      {"parameter", "scale_error.x"},
                      {"limit", 0.002},
                      {"pass", true}}}}};
  const std::string text = standctl::result_text("s-1", doc);
  EXPECT_NE(line_with(text, "accelerometer.bias.x").find("m/s²"), std::string::npos) << text;
  EXPECT_NE(line_with(text, "gyroscope.bias.y").find("rad/s"), std::string::npos) << text;
  // 0.001 and its sigma 1e-5 and limit 0.002 in ppm.
  const std::string scale = line_with(text, "accelerometer.scale_error.x");
  EXPECT_NE(scale.find(" 1000 "), std::string::npos) << scale;
  EXPECT_NE(scale.find(" 10 "), std::string::npos) << scale;
  EXPECT_NE(scale.find("ppm"), std::string::npos) << scale;
  EXPECT_NE(scale.find(" 2000 "), std::string::npos) << scale;
  EXPECT_NE(line_with(text, "gyroscope.nonorthogonality.xy").find("µrad"), std::string::npos);
  EXPECT_NE(line_with(text, "accelerometer: rank 8").find("residual rms 0.002 m/s²"),
            std::string::npos)
      << text;
  EXPECT_NE(line_with(text, "gyroscope: rank 8").find("rad/s"), std::string::npos) << text;
}

TEST(StandctlResultText, ATriadNotCalibratedIsOneLine) {
  json none = calibrated_triad();
  none["bias"] = {nullptr, nullptr, nullptr};
  none["scale_error"] = {nullptr, nullptr, nullptr};
  none["nonorthogonality"] = {{"xy", nullptr}, {"xz", nullptr}, {"yz", nullptr}};
  none["rank"] = 0;
  const json doc = {{"accelerometer", calibrated_triad()}, {"gyroscope", none}};
  const std::string text = standctl::result_text("s-2", doc);
  EXPECT_EQ(count(text, "gyroscope"), 1u) << text;
  EXPECT_NE(line_with(text, "gyroscope").find("gyroscope: not calibrated"), std::string::npos)
      << text;
  EXPECT_EQ(count(text, "accelerometer."), 9u) << text;
  const json unidentifiable = {
      {"accelerometer", calibrated_triad()},
      {"gyroscope", {{"identifiable", false}, {"reason", "no rate steps"}}}};
  const std::string t2 = standctl::result_text("s-3", unidentifiable);
  EXPECT_EQ(count(t2, "gyroscope"), 1u) << t2;
  EXPECT_NE(line_with(t2, "gyroscope").find("no rate steps"), std::string::npos) << t2;
  EXPECT_EQ(standctl::absent_triad_line("accelerometer", calibrated_triad()), "");
}

TEST(StandctlResultText, EachUnobservableCombinationOnItsOwnLine) {
  const json doc = {{"accelerometer", calibrated_triad()}};
  const std::string text = standctl::result_text("s-4", doc);
  EXPECT_EQ(count(text, "  unobservable: "), 3u) << text;
  EXPECT_EQ(line_with(text, "scale_error.x - scale_error.y"),
            "  unobservable: scale_error.x - scale_error.y + nonorthogonality.xy");
  size_t longest = 0;
  for (size_t at = 0, end; at < text.size(); at = end + 1) {
    end = text.find('\n', at);
    if (end == std::string::npos) end = text.size();
    longest = std::max(longest, end - at);
  }
  EXPECT_LT(longest, 100u) << text;
}

// The whole text of `standctl result`, against text written out here: the table with a unit
// column (SI biases, ppm and µrad for the × 1e6 groups), an absent triad as one line, the
// fit line with its unit and each unobservable combination on a line of its own.
TEST(StandctlResultText, TheWholeTextAsExpected) {
  json acc = calibrated_triad();
  acc["unobservable"] = {"nonorthogonality.xz", "scale_error.z - nonorthogonality.yz"};
  const json doc = {
      {"method", "nonlinear"},
      {"angles", "encoder"},
      {"accelerometer", acc},
      {"gyroscope", {{"identifiable", false}, {"reason", "no rate steps"}}},
      {"record",
       {{"outcome", "fail"},
        {"parameters",
         {{{"triad", "accelerometer"}, {"parameter", "bias.x"}, {"limit", 0.05}, {"pass", true}},
          {{"triad", "accelerometer"},
           {"parameter", "scale_error.y"},
           {"limit", 0.001},
           {"pass", false}}}}}}};
  const std::string expected =
      "session s-9: method nonlinear, angles encoder, outcome fail\n"
      "PARAMETER                          VALUE  SIGMA   UNIT  LIMIT  JUDGED\n"
      "accelerometer.bias.x               0.01   0.0001  m/s²  0.05   pass\n"
      "accelerometer.bias.y               -0.03  0.0001  m/s²\n"
      "accelerometer.bias.z               0.001  0.0001  m/s²\n"
      "accelerometer.scale_error.x        1000   10      ppm\n"
      "accelerometer.scale_error.y        2000   10      ppm   1000   FAIL\n"
      "accelerometer.scale_error.z        -3000  10      ppm\n"
      "accelerometer.nonorthogonality.xy  100    10      µrad\n"
      "accelerometer.nonorthogonality.xz  -      -       µrad\n"
      "accelerometer.nonorthogonality.yz  -200   10      µrad\n"
      "gyroscope: not calibrated, not identifiable (no rate steps)\n"
      "accelerometer: rank 8, condition 12.5, residual rms 0.002 m/s²\n"
      "  unobservable: nonorthogonality.xz\n"
      "  unobservable: scale_error.z - nonorthogonality.yz\n";
  EXPECT_EQ(standctl::result_text("s-9", doc), expected);
}

TEST(StandctlPlansText, TheListingAsExpected) {
  const std::string expected =
      "NAME          STEPS  DURATION  TRIADS                   UNOBSERVABLE\n"
      "broken        -      -         -                        error: "
      "/etc/standd/plans/broken.toml:3: step[0].angles_deg.outer: number\n"
      "demo          24     1m36s     accelerometer,gyroscope  -\n"
      "six-position  6      1m36s     accelerometer            accelerometer rank 6: "
      "nonorthogonality.xy, nonorthogonality.xz, nonorthogonality.yz\n";
  EXPECT_EQ(standctl::plans_text(plan_listing()), expected);
  EXPECT_EQ(standctl::plans_text({{"plans", json::array()}}),
            "no plans in the daemon's plans_dirs\n");
}

json live_of(int steps, double acc_sigma, int rate_steps, double gyro_sigma) {
  auto triad = [](double sigma) {
    return json{{"bias", {0.0, 0.0, 0.0}},
                {"scale_error", {0.0, 0.0, 0.0}},
                {"nonorthogonality", {{"xy", 0.0}, {"xz", 0.0}, {"yz", 0.0}}},
                {"sigma",
                 {{"bias", {sigma, sigma, sigma}},
                  {"scale_error", {sigma, sigma, sigma}},
                  {"nonorthogonality", {{"xy", sigma}, {"xz", sigma}, {"yz", sigma}}}}}};
  };
  json live = {{"steps", steps}, {"method", "ekf"}, {"accelerometer", triad(acc_sigma)}};
  if (rate_steps > 0) {
    live["gyroscope"] = triad(gyro_sigma);
    live["gyroscope_steps"] = rate_steps;
  }
  return live;
}

TEST(StandctlLive, ALiveLineIsPrintedOnlyWhenItChanged) {
  standctl::LiveLinePrinter printer;
  const std::string first = printer.changed(live_of(12, 1e-4, 0, 0));
  EXPECT_EQ(first,
            "live: 12 steps, σ bias ≤ 0.0001 m/s², scale_error ≤ 100 ppm, nonorthogonality ≤ "
            "100 µrad");
  EXPECT_EQ(printer.changed(live_of(12, 1e-4, 0, 0)), "");  // the same live twice: one line
  // A rate step: the accelerometer line is not repeated, the gyroscope line appears.
  const std::string gyro = printer.changed(live_of(12, 1e-4, 9, 2e-5));
  EXPECT_EQ(gyro,
            "live gyroscope: 9 rate steps, σ bias ≤ 2e-05 rad/s, scale_error ≤ 20 ppm, "
            "nonorthogonality ≤ 20 µrad");
  EXPECT_EQ(gyro.find("live: 12"), std::string::npos) << gyro;
  EXPECT_EQ(printer.changed(live_of(12, 1e-4, 9, 2e-5)), "");
  EXPECT_NE(printer.changed(live_of(12, 1e-4, 10, 1.5e-5)).find("10 rate steps"),
            std::string::npos);
  // live_summary itself has both lines; show's table has both triads with units.
  EXPECT_EQ(count(standctl::live_summary(live_of(12, 1e-4, 9, 2e-5)), "\n"), 1u);
  const auto rows = standctl::live_rows(live_of(12, 1e-4, 9, 2e-5));
  ASSERT_EQ(rows.size(), 18u);
  EXPECT_EQ(rows[9][0], "gyroscope.bias.x");
  EXPECT_NE(rows[9][2].find("rad/s"), std::string::npos) << rows[9][2];
  EXPECT_NE(rows[3][2].find("ppm"), std::string::npos) << rows[3][2];
}

}  // namespace
}  // namespace calstand::test
