// The plan keys of issue 7: [stop_early] (1σ targets of the live accelerometer estimate) and
// record = "allan" (a noise recording step); of issue 14: [stop_early] gyroscope (targets of
// the live gyroscope re-solve) and dwell_target (adaptive dwell): accepted forms and located
// errors.
#include <gtest/gtest.h>

#include <string>
#include <vector>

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

// Each text is refused at `line` of p.toml, naming `key` and saying `what`.
struct ErrorCase {
  std::string text, key, what;
  int line;
};

void expect_errors(const std::vector<ErrorCase>& cases) {
  for (const auto& c : cases) {
    const LocatedError e = plan_error_of(c.text);
    EXPECT_EQ(e.key(), c.key) << e.what();
    EXPECT_NE(std::string(e.what()).find(c.what), std::string::npos) << e.what();
    EXPECT_EQ(e.line(), c.line) << e.what();
    EXPECT_EQ(std::string(e.what()).rfind("p.toml:", 0), 0u) << e.what();
  }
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
  expect_errors({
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
       "stop_early.gyroscope", "does not calibrate the gyroscope", 5},
      {"name = \"p\"\ncalibrate = [\"gyroscope\"]\n[stop_early]\naccelerometer = {bias = 1e-3}\n"
       "[[step]]\nangles_deg = {inner = 0}\nrate_dps = {outer = 60}\nrevolutions = 1\n",
       "stop_early.accelerometer", "does not calibrate the accelerometer", 4},
  });
}

// Both triads: static steps, then rate steps (both signs: the plan need not be observable to
// parse).
std::string both(const std::string& head) {
  return "name = \"p\"\n" + head +
         "\n[[step]]\nangles_deg = {outer = 0, inner = 0}\n"
         "[[step]]\nangles_deg = {inner = 90}\nrate_dps = {outer = 60}\nrevolutions = 1\n"
         "[[step]]\nangles_deg = {inner = 90}\nrate_dps = {outer = -60}\nrevolutions = 1\n";
}

TEST(PlanStopEarly, BothTriadsTakeTargets) {
  const auto p = parse_plan(both("[stop_early]\naccelerometer = {bias = 1e-3}\n"
                                 "gyroscope = {bias = 2e-5, scale_error = 1e-4, "
                                 "nonorthogonality = 3e-4}"),
                            "p.toml");
  ASSERT_TRUE(p.stop_early);
  EXPECT_DOUBLE_EQ(*p.stop_early->bias, 1e-3);
  ASSERT_TRUE(p.stop_early_gyroscope);
  EXPECT_DOUBLE_EQ(*p.stop_early_gyroscope->bias, 2e-5);
  EXPECT_DOUBLE_EQ(*p.stop_early_gyroscope->scale_error, 1e-4);
  EXPECT_DOUBLE_EQ(*p.stop_early_gyroscope->nonorthogonality, 3e-4);
  // Either triad alone, in a plan that calibrates both (the other's steps all run).
  const auto g = parse_plan(both("[stop_early]\ngyroscope = {scale_error = 1e-4}"), "p.toml");
  EXPECT_FALSE(g.stop_early);
  ASSERT_TRUE(g.stop_early_gyroscope);
  EXPECT_FALSE(g.stop_early_gyroscope->bias);
  const auto a = parse_plan(both("[stop_early]\naccelerometer = {bias = 1e-3}"), "p.toml");
  EXPECT_TRUE(a.stop_early);
  EXPECT_FALSE(a.stop_early_gyroscope);
}

TEST(PlanStopEarly, GyroscopeTargetsLocatedErrors) {
  expect_errors({
      {both("[stop_early]\ngyroscope = {bias = -1e-5}"), "stop_early.gyroscope.bias",
       "greater than 0", 3},
      {both("[stop_early]\ngyroscope = {scale_error = 0}"), "stop_early.gyroscope.scale_error",
       "greater than 0", 3},
      {both("[stop_early]\ngyroscope = {nonorthogonality = nan}"),
       "stop_early.gyroscope.nonorthogonality", "finite", 3},
      {both("[stop_early]\ngyroscope = {}"), "stop_early.gyroscope", "at least one", 3},
      {both("[stop_early]\ngyroscope = {bias_radps = 1e-5}"), "stop_early.gyroscope.bias_radps", "",
       3},
      {both("[stop_early]\n"), "stop_early.accelerometer", "or gyroscope", 2},
      // A gyroscope target acts on rate steps: refused in a plan without any.
      {"name = \"p\"\n[stop_early]\ngyroscope = {bias = 1e-5}\n[[step]]\n"
       "angles_deg = {outer = 0, inner = 0}\n",
       "stop_early.gyroscope", "rate steps", 3},
  });
}

TEST(PlanDwellTarget, ParsesAndAppliesToStaticStepsOnly) {
  const auto p = parse_plan(both("dwell_s = 20\n"
                                 "dwell_target = {acc_mps2 = 2e-4, gyro_radps = 3e-5, min_s = 2}"),
                            "p.toml");
  ASSERT_TRUE(p.dwell_target);
  EXPECT_DOUBLE_EQ(*p.dwell_target->acc_mps2, 2e-4);
  EXPECT_DOUBLE_EQ(*p.dwell_target->gyro_radps, 3e-5);
  EXPECT_DOUBLE_EQ(p.dwell_target->min_s, 2.0);
  EXPECT_TRUE(p.dwell_target_for(p.steps[0]));
  EXPECT_FALSE(p.dwell_target_for(p.steps[1]));  // a rate step lasts whole revolutions
  // The default minimum; a noise recording keeps its whole dwell.
  const auto q =
      parse_plan(plan("dwell_target = {acc_mps2 = 1e-4}", "record = \"allan\""), "p.toml");
  ASSERT_TRUE(q.dwell_target);
  EXPECT_FALSE(q.dwell_target->gyro_radps);
  EXPECT_DOUBLE_EQ(q.dwell_target->min_s, 1.0);
  EXPECT_FALSE(q.dwell_target_for(q.steps[0]));
  EXPECT_TRUE(q.dwell_target_for(q.steps[1]));
  EXPECT_FALSE(parse_plan(plan(""), "p.toml").dwell_target);
}

TEST(PlanDwellTarget, LocatedErrors) {
  expect_errors({
      {plan("dwell_target = {acc_mps2 = -1e-4}"), "dwell_target.acc_mps2", "greater than 0", 3},
      {plan("dwell_target = {acc_mps2 = 0}"), "dwell_target.acc_mps2", "greater than 0", 3},
      {plan("dwell_target = {acc_mps2 = inf}"), "dwell_target.acc_mps2", "finite", 3},
      {plan("dwell_target = {acc = 1e-4}"), "dwell_target.acc", "", 3},
      {plan("dwell_target = {min_s = 2}"), "dwell_target", "acc_mps2 or gyro_radps", 3},
      {plan("dwell_target = {acc_mps2 = 1e-4, min_s = -1}"), "dwell_target.min_s", "greater than 0",
       3},
      {plan("dwell_target = {acc_mps2 = 1e-4, min_s = 30}"), "dwell_target.min_s", "dwell_s", 3},
      // A target for a triad the plan does not calibrate (plan() calibrates the accelerometer).
      {plan("dwell_target = {gyro_radps = 1e-5}"), "dwell_target.gyro_radps",
       "does not calibrate the gyroscope", 3},
      {"name = \"p\"\ncalibrate = [\"gyroscope\"]\ndwell_target = {acc_mps2 = 1e-4}\n[[step]]\n"
       "angles_deg = {outer = 0, inner = 0}\n",
       "dwell_target.acc_mps2", "does not calibrate the accelerometer", 3},
  });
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
