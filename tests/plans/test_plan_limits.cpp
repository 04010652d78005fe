// The bounds of planning/plan_limits.hpp: plans that parse but would misbehave on a stand (the
// absurd numbers of issue 11, NaN and infinity, 10⁵ steps, a 1 MiB+ text) are refused by
// validate_plan_against_stand with the step and key located; every built-in plan keeps them.
#include <gtest/gtest.h>

#include <filesystem>

#include "config/load_config.hpp"
#include "config/read_text_file.hpp"
#include "planning/plan.hpp"
#include "planning/plan_limits.hpp"
#include "planning/validate_plan.hpp"

namespace calstand::plans {
namespace {

const config::StandConfig& stand() {
  static const config::StandConfig c =
      config::load_stand_config(std::string(CALSTAND_SOURCE_DIR) + "/config/standd.example.toml");
  return c;
}

std::string head(const std::string& extra) {
  return "name = \"p\"\nsettle_s = 1.0\ndwell_s = 2.0\n" + extra + "\n";
}
const std::string kStatic = "[[step]]\nangles_deg = {outer = 0.0, inner = 90.0}\n";

// Problems of a plan text (parsing must succeed: these plans are well-formed TOML).
std::vector<std::string> problems(const std::string& text) {
  std::vector<std::string> out;
  for (const auto& e : validate_plan_against_stand(parse_plan(text, "p.toml"), stand()))
    out.push_back(e.what());
  return out;
}

::testing::AssertionResult refused_with(const std::string& text, const std::string& part) {
  const auto p = problems(text);
  for (const auto& m : p)
    if (m.find(part) != std::string::npos) return ::testing::AssertionSuccess();
  auto r = ::testing::AssertionFailure() << "no problem mentions '" << part << "'; got:";
  for (const auto& m : p) r << "\n  " << m;
  return r;
}

TEST(PlanLimits, TheAbsurdPlansOfTheIssueAreRefusedAtTheirKey) {
  EXPECT_TRUE(refused_with("name = \"p\"\nsettle_s = 1e300\n" + kStatic,
                           "p.toml:2: settle_s: 1e+300 s is outside 0..3600 s"));
  EXPECT_TRUE(refused_with("name = \"p\"\n\ndwell_s = 1e12\n" + kStatic,
                           "p.toml:3: dwell_s: 1e+12 s is outside 0..3600 s"));
  EXPECT_TRUE(refused_with(
      head("") +
          "[[step]]\nangles_deg = {inner = 0.0}\nrate_dps = {outer = 1e-300}\nrevolutions = 1\n",
      "p.toml:5: step[1].rate_dps.outer: 1e-300°/s is below the least rate 0.1°/s"));
  EXPECT_TRUE(
      refused_with(head("") + "[[step]]\nangles_deg = {outer = 0, inner = 0}\nsettle_s = 3600.5\n",
                   "step[1].settle_s: 3600.5 s is outside 0..3600 s"));
  // A rate step's acquisition is its turns: 10 revolutions at 0.5°/s take two hours.
  EXPECT_TRUE(refused_with(
      head("") +
          "[[step]]\nangles_deg = {inner = 0.0}\nrate_dps = {outer = 0.5}\nrevolutions = 10\n",
      "10 revolutions at 0.5°/s take 7200 s; a step acquires at most 3600 s"));
}

TEST(PlanLimits, NanAndInfinityAreRefusedWhereTheyAreRead) {
  // TOML has nan and inf; the reader refuses them at the value's line (a 400 in standd).
  for (const std::string& text :
       {head("") + "[[step]]\nangles_deg = {outer = nan, inner = 0.0}\n",
        "name = \"p\"\nsettle_s = inf\n" + kStatic,
        head("") + "[[step]]\nangles_deg = {outer = 0, inner = 0}\ndwell_s = nan\n",
        head("") +
            "[[step]]\nangles_deg = {inner = 0.0}\nrate_dps = {outer = -inf}\nrevolutions = 1\n",
        head("") + "[[step]]\nprompt = \"turn\"\nmount = {alpha_deg = inf}\n"}) {
    try {
      parse_plan(text, "p.toml");
      ADD_FAILURE() << "accepted:\n" << text;
    } catch (const LocatedError& e) {
      EXPECT_NE(std::string(e.what()).find("must be a finite number"), std::string::npos)
          << e.what();
      EXPECT_GT(e.line(), 1);
    }
  }
}

TEST(PlanLimits, AtMostTenThousandStepsAndOneMebibyte) {
  std::string many = head("");
  for (int i = 0; i < 10001; ++i) many += "[[step]]\nangles_deg={outer=0,inner=0}\n";
  ASSERT_LT(many.size(), kMaxPlanBytes);  // refused for its steps, not its size
  const auto p = problems(many);
  ASSERT_EQ(p.size(), 1u) << "one message, not one per step";
  EXPECT_NE(p[0].find("step: 10001 steps; a plan has at most 10000"), std::string::npos) << p[0];

  std::string exactly = head("") + kStatic;
  exactly += "#" + std::string(kMaxPlanBytes - exactly.size() - 2, 'x') + "\n";
  ASSERT_EQ(exactly.size(), kMaxPlanBytes);
  EXPECT_TRUE(problems(exactly).empty());
  EXPECT_TRUE(
      refused_with(exactly + "\n", "plan: 1048577 bytes; a plan is at most 1048576 bytes (1 MiB)"));
  EXPECT_TRUE(check_plan_size(50 * 1024 * 1024, "big.toml"));
  EXPECT_FALSE(check_plan_size(kMaxPlanBytes, "ok.toml"));
}

TEST(PlanLimits, ValuesAtTheBoundsAreAccepted) {
  EXPECT_TRUE(
      problems(head("") +
               "[[step]]\nangles_deg = {outer = 0, inner = 0}\nsettle_s = 3600\ndwell_s = 3600\n")
          .empty());
  EXPECT_TRUE(
      problems(head("") + "[[step]]\nangles_deg = {outer = 0, inner = 0}\nsettle_s = 0\n").empty());
  // 0.1°/s is the least rate; 1 revolution at 0.1°/s is exactly the hour.
  EXPECT_TRUE(
      problems(head("") +
               "[[step]]\nangles_deg = {inner = 0.0}\nrate_dps = {outer = -0.1}\nrevolutions = 1\n")
          .empty());
}

TEST(PlanLimits, EveryBuiltInPlanKeepsThem) {
  for (const auto& f :
       std::filesystem::directory_iterator(std::string(CALSTAND_SOURCE_DIR) + "/plans")) {
    if (f.path().extension() != ".toml") continue;
    const std::string path = f.path().string();
    const Plan p = parse_plan(config::read_text_file(path), path);
    EXPECT_TRUE(check_plan_limits(p, stand()).empty()) << path;
  }
}

}  // namespace
}  // namespace calstand::plans
