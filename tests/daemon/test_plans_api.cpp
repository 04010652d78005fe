// GET /v1/plans and GET /v1/plans/{name} (issue 12 item 2) through the real StanddBackend of
// rig.hpp: the plans in plans_dirs read at every call, a broken one listed with its located
// error, observability on this stand, and the planned angles of every step; and the acceptance
// case over real HTTP: the real HttpServer in front of that backend on a Unix socket, curl and
// the real standctl binary as child processes, a plan dropped into plans_dirs while it runs.

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <future>

#include "api/server/http_server.hpp"
#include "planning/plan.hpp"
#include "rig.hpp"

namespace calstand::daemon::testing {
namespace {

std::string shipped(const std::string& name) {
  return read_text(std::string(CALSTAND_SOURCE_DIR) + "/plans/" + name + ".toml");
}

nlohmann::json list(Rig& rig) {
  const ApiReply r = rig.backend_->list_plans();
  EXPECT_EQ(r.status, 200) << r.body;
  return nlohmann::json::parse(r.body);
}

const nlohmann::json* find(const nlohmann::json& listing, const std::string& name) {
  for (const auto& p : listing["plans"])
    if (p["name"] == name) return &p;
  return nullptr;
}

TEST(PlansApi, APlanDroppedIntoPlansDirAfterStartIsListed) {
  Rig rig;
  EXPECT_EQ(find(list(rig), "late"), nullptr);
  rig.write_plan("late", shipped("demo"));
  rig.write_plan("a-first", shipped("rate-two-axis"));
  const nlohmann::json listing = list(rig);
  ASSERT_EQ(listing["plans"].size(), 2u) << listing.dump();
  EXPECT_EQ(listing["plans"][0]["name"], "a-first");  // sorted by name
  const nlohmann::json* late = find(listing, "late");
  ASSERT_NE(late, nullptr);
  EXPECT_EQ((*late)["description"],
            "quick demo: 12 static attitudes and 12 rate steps, both triads");
  EXPECT_EQ((*late)["steps"], 24);
  EXPECT_EQ((*late)["triads"], nlohmann::json({"accelerometer", "gyroscope"}));
  EXPECT_NE((*late)["source"].get<std::string>().find("/plans/late.toml"), std::string::npos);
  // 12 statics of 0.5 s settle + 2 s dwell, 12 one-revolution spins at 120 °/s after 0.5 s
  // settle.
  EXPECT_NEAR((*late)["duration_s"].get<double>(), 12 * (0.5 + 2.0) + 12 * (0.5 + 3.0), 1e-9);
  EXPECT_EQ((*late)["observability"]["accelerometer"]["rank"], 9);
  EXPECT_EQ((*late)["observability"]["gyroscope"]["rank"], 9);
  EXPECT_TRUE((*late)["observability"]["gyroscope"]["unobservable"].empty());
  EXPECT_FALSE(late->contains("positions"));
  EXPECT_FALSE(late->contains("error"));
}

TEST(PlansApi, ObservabilityIsJudgedOnThisStand) {
  Rig rig;
  rig.write_plan("six", shipped("six-position"));
  const nlohmann::json listing = list(rig);
  const nlohmann::json* six = find(listing, "six");
  ASSERT_NE(six, nullptr);
  const auto& acc = (*six)["observability"]["accelerometer"];
  EXPECT_EQ(acc["rank"], 6);  // the three pairs stay out (plans/six-position.toml)
  EXPECT_EQ(acc["unobservable"].size(), 3u) << acc.dump();
  EXPECT_EQ((*six)["triads"], nlohmann::json({"accelerometer"}));
  EXPECT_FALSE((*six)["observability"].contains("gyroscope"));  // only the calibrated triads
}

TEST(PlansApi, ABrokenPlanIsListedWithItsLocatedErrorBesideTheOthers) {
  Rig rig;
  rig.write_plan("good", shipped("demo"));
  rig.write_plan("broken", "name = \"broken\"\n[[step]]\nangles_deg = {outer = \"ninety\"}\n");
  rig.write_plan("alien", "name = \"alien\"\n[[step]]\nangles_deg = {tilt = 10.0}\n");
  const nlohmann::json listing = list(rig);
  ASSERT_EQ(listing["plans"].size(), 3u);
  const nlohmann::json* broken = find(listing, "broken");
  ASSERT_NE(broken, nullptr);
  const std::string error = (*broken)["error"];
  EXPECT_NE(error.find("broken.toml:3"), std::string::npos) << error;
  EXPECT_FALSE(broken->contains("steps"));
  const nlohmann::json* alien = find(listing, "alien");
  ASSERT_NE(alien, nullptr);
  EXPECT_NE((*alien)["error"].get<std::string>().find("tilt"), std::string::npos);
  ASSERT_NE(find(listing, "good"), nullptr);
  EXPECT_EQ((*find(listing, "good"))["steps"], 24);

  const ApiReply one = rig.backend_->get_plan("broken");
  EXPECT_EQ(one.status, 422);
  EXPECT_EQ(nlohmann::json::parse(one.body)["error"], error);
}

TEST(PlansApi, UnknownPlanIs404) {
  Rig rig;
  const ApiReply r = rig.backend_->get_plan("no-such-plan");
  EXPECT_EQ(r.status, 404) << r.body;
  EXPECT_NE(nlohmann::json::parse(r.body)["error"].get<std::string>().find("no-such-plan"),
            std::string::npos);
  EXPECT_EQ(rig.backend_->get_plan("../etc/passwd").status, 400);
}

// The angle a target stands for, in [0, 360).
double wrapped(double deg) { return std::fmod(std::fmod(deg, 360.0) + 360.0, 360.0); }

TEST(PlansApi, OnePlanHasThePlannedAnglesOfEveryStep) {
  Rig rig;
  const std::string text = shipped("demo");
  rig.write_plan("demo", text);
  const ApiReply r = rig.backend_->get_plan("demo");
  ASSERT_EQ(r.status, 200) << r.body;
  const nlohmann::json j = nlohmann::json::parse(r.body);
  EXPECT_EQ(j["name"], "demo");
  EXPECT_EQ(j["steps"], 24);
  const plans::Plan plan = plans::parse_plan(text, "demo.toml");
  ASSERT_EQ(j["positions"].size(), plan.steps.size());
  for (size_t i = 0; i < plan.steps.size(); ++i) {
    const nlohmann::json& pos = j["positions"][i];
    const plans::PlanStep& s = plan.steps[i];
    EXPECT_EQ(pos["step"], i + 1);
    EXPECT_EQ(pos["kind"], s.kind == plans::StepKind::rate_step ? "rate" : "static");
    ASSERT_EQ(pos["angles_deg"].size(), s.angles_deg.size()) << pos.dump();
    for (const auto& [axis, angle] : s.angles_deg) {
      EXPECT_DOUBLE_EQ(pos["angles_deg"][axis].get<double>(), angle);
      // The planned target is the plan's angle or one of its k·360° equivalents.
      ASSERT_TRUE(pos["target_deg"][axis].is_number()) << pos.dump();
      EXPECT_NEAR(wrapped(pos["target_deg"][axis].get<double>()), wrapped(angle), 1e-9);
    }
    if (s.kind == plans::StepKind::rate_step) {
      EXPECT_EQ(pos["rate_axis"], s.rate_axis);
      EXPECT_DOUBLE_EQ(pos["rate_dps"].get<double>(), s.rate_dps);
      EXPECT_EQ(pos["spin"]["axis"], s.rate_axis);
    }
  }
}

std::string quoted(const std::string& s) {
  std::string out = "'";
  for (const char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

struct Child {
  int code = -1;
  std::string out;
};

// `cmd` in a shell while this thread runs the rig's io_context (the server and the backend
// live on it, as in standd), until the child has exited.
Child run_while_serving(Rig& rig, const std::string& cmd) {
  const std::string out_path = rig.state_dir_ + "/child.out";
  auto done = std::async(std::launch::async, [&] {
    return std::system((cmd + " >" + quoted(out_path) + " 2>&1 </dev/null").c_str());
  });
  while (done.wait_for(std::chrono::milliseconds(0)) != std::future_status::ready)
    rig.io_.run_for(std::chrono::milliseconds(10));
  const int status = done.get();
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, read_text(out_path)};
}

TEST(PlansApi, OverHttpAPlanDroppedIntoPlansDirIsListedByCurlAndStandctl) {
  Rig rig;
  rig.write_plan("demo", shipped("demo"));
  const std::string socket = rig.state_dir_ + "/api.sock";
  http::HttpServer server(rig.io_, *rig.backend_, "unix:" + socket, std::nullopt);
  ASSERT_TRUE(server.start());
  const std::string curl = "curl -sS --max-time 20 --unix-socket " + quoted(socket) +
                           " -w '\\n%{http_code}' http://localhost";
  const std::string standctl =
      "env -u STANDD_TOKEN_FILE -u STANDD_API " +
      quoted(std::string(CALSTAND_BINARY_DIR) + "/tools/standctl/standctl") + " --api " +
      quoted("unix:" + socket);
  auto listed = [&] {
    const Child c = run_while_serving(rig, curl + "/v1/plans");
    EXPECT_EQ(c.code, 0) << c.out;
    const auto nl = c.out.rfind('\n');
    EXPECT_EQ(c.out.substr(nl + 1), "200") << c.out;
    return nlohmann::json::parse(c.out.substr(0, nl));
  };
  const nlohmann::json before = listed();
  ASSERT_EQ(before["plans"].size(), 1u) << before.dump();
  EXPECT_EQ(before["plans"][0]["name"], "demo");

  rig.write_plan("dropped", shipped("six-position"));  // the daemon is not restarted
  const nlohmann::json after = listed();
  ASSERT_EQ(after["plans"].size(), 2u) << after.dump();
  const nlohmann::json& dropped = after["plans"][1];
  EXPECT_EQ(dropped["name"], "dropped");
  EXPECT_EQ(dropped["steps"], 6);
  EXPECT_EQ(dropped["observability"]["accelerometer"]["rank"], 6);

  const Child text = run_while_serving(rig, standctl + " plans");
  EXPECT_EQ(text.code, 0) << text.out;
  const auto at = text.out.find("\ndropped ");
  ASSERT_NE(at, std::string::npos) << text.out;
  const std::string line = text.out.substr(at + 1, text.out.find('\n', at + 1) - at - 1);
  EXPECT_NE(line.find(" 6 "), std::string::npos) << line;
  EXPECT_NE(line.find("accelerometer rank 6: "), std::string::npos) << line;
  const Child json = run_while_serving(rig, standctl + " --json plans");
  EXPECT_EQ(json.code, 0) << json.out;
  EXPECT_EQ(nlohmann::json::parse(json.out), after);

  const Child one = run_while_serving(rig, curl + "/v1/plans/dropped");
  const auto nl = one.out.rfind('\n');
  EXPECT_EQ(one.out.substr(nl + 1), "200") << one.out;
  EXPECT_EQ(nlohmann::json::parse(one.out.substr(0, nl))["positions"].size(), 6u);
  const Child detail = run_while_serving(rig, standctl + " plans dropped");
  EXPECT_EQ(detail.code, 0) << detail.out;
  EXPECT_NE(detail.out.find("plan dropped: "), std::string::npos) << detail.out;
  server.stop();
  rig.io_.run_for(std::chrono::milliseconds(20));
}

}  // namespace
}  // namespace calstand::daemon::testing
