// The plan keys of issue 7: [stop_early] (1σ targets of the live accelerometer estimate) and
// record = "allan" (a noise recording step): accepted forms and located errors.
#include <gtest/gtest.h>

#include <string>

#include "common/located_error.hpp"
#include "planning/plan.hpp"
#include "tests/plans/plan_error_of.hpp"

using calstand::LocatedError;
using calstand::plans::parse_plan;

namespace {

std::string plan(const std::string& head, const std::string& step_extra = "") {
  return "name = \"p\"\ncalibrate = [\"accelerometer\"]\n" + head +
         "\n[[step]]\nangles_deg = {outer = 0, inner = 0}\n" + step_extra +
         "\n[[step]]\nangles_deg = {outer = 90, inner = 0}\n";
}

TEST(PlanStopEarly, ParsesTheTargets) {
  const auto p = parse_plan(plan("[stop_early]\naccelerometer = {bias = 1e-3, scale_error = 1e-4, "
                                 "nonorthogonality = 2e-4}"),
                            "p.toml");
  ASSERT_TRUE(p.stop_early);
  EXPECT_DOUBLE_EQ(*p.stop_early->bias, 1e-3);
  EXPECT_DOUBLE_EQ(*p.stop_early->scale_error, 1e-4);
  EXPECT_DOUBLE_EQ(*p.stop_early->nonorthogonality, 2e-4);
  const auto q = parse_plan(plan("[stop_early]\naccelerometer = {bias = 5e-4}"), "p.toml");
  ASSERT_TRUE(q.stop_early);
  EXPECT_FALSE(q.stop_early->scale_error);
  EXPECT_FALSE(parse_plan(plan(""), "p.toml").stop_early);
}

TEST(PlanStopEarly, LocatedErrors) {
  struct Case {
    std::string text, key, what;
    int line;
  };
  const Case cases[] = {
      {plan("[stop_early]\naccelerometer = {bias = 0}"), "stop_early.accelerometer.bias",
       "greater than 0", 4},
      {plan("[stop_early]\naccelerometer = {bias = -1e-3}"), "stop_early.accelerometer.bias",
       "greater than 0", 4},
      {plan("[stop_early]\naccelerometer = {bias = inf}"), "stop_early.accelerometer.bias",
       "finite", 4},
      {plan("[stop_early]\naccelerometer = {bais = 1e-3}"), "stop_early.accelerometer.bais", "", 4},
      {plan("[stop_early]\naccelerometer = {}"), "stop_early.accelerometer", "at least one", 4},
      {plan("[stop_early]\nsigma = 1e-3"), "stop_early.accelerometer", "is required", 3},
      {plan("[stop_early]\naccelerometer = {bias = 1e-3}\ngyroscope = {bias = 1e-4}"),
       "stop_early.gyroscope", "", 5},
      {"name = \"p\"\n[stop_early]\naccelerometer = {bias = 1e-3}\n[[step]]\n"
       "angles_deg = {outer = 0, inner = 0}\n",
       "stop_early", "calibrate = [\"accelerometer\"]", 2},
  };
  for (const auto& c : cases) {
    const LocatedError e = plan_error_of(c.text);
    EXPECT_EQ(e.key(), c.key) << e.what();
    EXPECT_NE(std::string(e.what()).find(c.what), std::string::npos) << e.what();
    EXPECT_EQ(e.line(), c.line) << e.what();
    EXPECT_EQ(std::string(e.what()).rfind("p.toml:", 0), 0u) << e.what();
  }
}

TEST(PlanAllanRecord, StaticStepOnly) {
  const auto p = parse_plan(plan("", "record = \"allan\"\ndwell_s = 600"), "p.toml");
  ASSERT_EQ(p.steps.size(), 2u);
  EXPECT_TRUE(p.steps[0].allan_record);
  EXPECT_FALSE(p.steps[1].allan_record);
  EXPECT_DOUBLE_EQ(p.dwell_for(p.steps[0]), 600.0);

  auto e = plan_error_of(plan("", "record = \"adev\""));
  EXPECT_EQ(e.key(), "step.record") << e.what();
  EXPECT_EQ(e.line(), 6) << e.what();
  e = plan_error_of(
      "name = \"p\"\n[[step]]\nangles_deg = {inner = 0}\nrate_dps = {outer = 60}\n"
      "revolutions = 1\nrecord = \"allan\"\n");
  EXPECT_NE(std::string(e.what()).find("only a static step"), std::string::npos) << e.what();
  e = plan_error_of("name = \"p\"\n[[step]]\nprompt = \"flip it\"\nrecord = \"allan\"\n");
  EXPECT_NE(std::string(e.what()).find("only a static step"), std::string::npos) << e.what();
  e = plan_error_of(
      "name = \"p\"\n[[step]]\nangles_deg = {outer = 0, inner = 0}\nrecord = \"allan\"\n");
  EXPECT_NE(std::string(e.what()).find("steps to calibrate with"), std::string::npos) << e.what();
}

}  // namespace
