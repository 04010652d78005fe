// Plan format (docs/plans.md): a hand-written plan in the documented format is accepted with every
// value, malformed plans fail with "FILE:LINE: key: what", and validation against a stand
// names the step and the axis.
#include <gtest/gtest.h>

#include <sstream>

#include "common/located_error.hpp"
#include "config/load_config.hpp"
#include "config/read_text_file.hpp"
#include "planning/plan.hpp"
#include "planning/validate_plan.hpp"
#include "tests/plans/example_stand.hpp"
#include "tests/plans/plan_error_of.hpp"

using calstand::LocatedError;
using calstand::plans::parse_plan;
using calstand::plans::StepKind;

namespace {

// Written by hand after docs/plans.md, not generated.
const char* kSpecPlan = R"(name = "hand"
description = "written from docs/plans.md"
settle_s = 2.0
dwell_s = 10.0
calibrate = ["accelerometer", "gyroscope"]

[limits]
accelerometer = {bias = 0.02, scale_error = 0.005, nonorthogonality = 0.005}
gyroscope     = {bias = 0.005, scale_error = 0.01}

[[step]]
angles_deg = {outer = 0.0, inner = 90.0}

[[step]]
angles_deg = {inner = 90.0}
rate_dps = {outer = 60.0}
revolutions = 2

[[step]]
prompt = "Turn the IMU on its side, x axis up"

[[step]]
angles_deg = {outer = 180, inner = -90}
settle_s = 5
dwell_s = 20.5
)";

std::string replace(std::string s, const std::string& from, const std::string& to) {
  const auto pos = s.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  return s.replace(pos, from.size(), to);
}

using calstand::planning_test::example_stand;

}  // namespace

TEST(PlanParse, SpecFormatPlanIsAcceptedWithEveryValue) {
  const auto p = parse_plan(kSpecPlan, "hand.toml");
  EXPECT_EQ(p.name, "hand");
  EXPECT_EQ(p.description, "written from docs/plans.md");
  EXPECT_DOUBLE_EQ(p.settle_s, 2.0);
  EXPECT_DOUBLE_EQ(p.dwell_s, 10.0);
  EXPECT_TRUE(p.calibrate_accelerometer);
  EXPECT_TRUE(p.calibrate_gyroscope);
  ASSERT_TRUE(p.limits.accelerometer.has_value());
  EXPECT_DOUBLE_EQ(*p.limits.accelerometer->bias, 0.02);
  EXPECT_DOUBLE_EQ(*p.limits.accelerometer->nonorthogonality, 0.005);
  ASSERT_TRUE(p.limits.gyroscope.has_value());
  EXPECT_DOUBLE_EQ(*p.limits.gyroscope->scale_error, 0.01);
  EXPECT_FALSE(p.limits.gyroscope->nonorthogonality.has_value());
  ASSERT_EQ(p.steps.size(), 4u);
  EXPECT_EQ(p.steps[0].kind, StepKind::static_step);
  EXPECT_DOUBLE_EQ(p.steps[0].angles_deg.at("inner"), 90.0);
  EXPECT_EQ(p.steps[0].line, 11);
  EXPECT_EQ(p.steps[1].kind, StepKind::rate_step);
  EXPECT_EQ(p.steps[1].rate_axis, "outer");
  EXPECT_DOUBLE_EQ(p.steps[1].rate_dps, 60.0);
  EXPECT_EQ(p.steps[1].revolutions, 2);
  EXPECT_DOUBLE_EQ(calstand::plans::step_duration_s(p, p.steps[1]), 2.0 + 12.0);
  EXPECT_EQ(p.steps[2].kind, StepKind::prompt);
  EXPECT_EQ(p.steps[2].prompt, "Turn the IMU on its side, x axis up");
  EXPECT_DOUBLE_EQ(p.settle_for(p.steps[3]), 5.0);
  EXPECT_DOUBLE_EQ(p.dwell_for(p.steps[3]), 20.5);
  EXPECT_DOUBLE_EQ(p.steps[3].angles_deg.at("outer"), 180.0);  // integers are numbers too
}

TEST(PlanParse, DefaultsWhenOptionalKeysAreAbsent) {
  const auto p = parse_plan("name = \"x\"\n[[step]]\nangles_deg = {a = 1}\n", "p.toml");
  EXPECT_DOUBLE_EQ(p.settle_s, 2.0);
  EXPECT_DOUBLE_EQ(p.dwell_s, 10.0);
  EXPECT_TRUE(p.calibrate_accelerometer && p.calibrate_gyroscope);
  EXPECT_FALSE(p.limits.accelerometer || p.limits.gyroscope);
}

TEST(PlanParse, MalformedPlansNameLineAndKey) {
  struct Case {
    const char* name;
    std::string from, to;
    int line;
    const char* key;
    const char* what;
  };
  const std::vector<Case> cases = {
      {"missing name", "name = \"hand\"", "nam = \"hand\"", 1, "name", "required"},
      {"typo at the top", "settle_s = 2.0", "settle = 2.0", 3, "settle", "unknown key"},
      {"typo in a step", "settle_s = 5", "setle_s = 5", 24, "step.setle_s", "unknown"},
      {"rate without revolutions", "revolutions = 2", "", 14, "step.revolutions", "required"},
      {"fractional revolutions", "revolutions = 2", "revolutions = 1.5", 17, "step.revolutions",
       "integer"},
      {"two rate axes", "rate_dps = {outer = 60.0}", "rate_dps = {outer = 60.0, inner = 5}", 16,
       "step.rate_dps", "exactly one"},
      {"zero rate", "rate_dps = {outer = 60.0}", "rate_dps = {outer = 0}", 16, "step.rate_dps",
       "not be 0"},
      {"string angle", "{outer = 0.0, inner = 90.0}", "{outer = 0.0, inner = \"90\"}", 12,
       "step.angles_deg.inner", "number"},
      {"negative dwell", "dwell_s = 20.5", "dwell_s = -1", 25, "step.dwell_s", "negative"},
      {"unknown triad", "\"accelerometer\", \"gyroscope\"]", "\"accelerometer\", \"magnetometer\"]",
       5, "calibrate", "magnetometer"},
      {"negative limit", "bias = 0.02", "bias = -0.02", 8, "limits.accelerometer.bias",
       "greater than 0"},
      {"unknown limit group", "gyroscope     = {", "gyro     = {", 9, "limits.gyro", "unknown"},
      {"empty prompt", "prompt = \"Turn the IMU on its side, x axis up\"", "prompt = \"\"", 20,
       "step.prompt", "operator"},
      {"syntax", "settle_s = 5", "settle_s = 5 5", 24, "", "TOML syntax"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.name);
    const LocatedError e = plan_error_of(replace(kSpecPlan, c.from, c.to));
    EXPECT_EQ(e.file(), "p.toml");
    EXPECT_EQ(e.line(), c.line) << e.what();
    EXPECT_EQ(e.key(), c.key) << e.what();
    EXPECT_NE(std::string(e.what()).find(c.what), std::string::npos) << e.what();
  }
  EXPECT_EQ(plan_error_of("name = \"x\"\n").key(), "step");
}

TEST(PlanValidate, SpecPlanFitsTheExampleStand) {
  const auto p = parse_plan(kSpecPlan, "hand.toml");
  EXPECT_TRUE(calstand::plans::validate_plan_against_stand(p, example_stand()).empty());
}

// Travel within the soft limits is travel planning's check (tests/plans/test_travel_plan.cpp):
// step 2's 120° and step 3's spin on a ±100° axis are not validation problems.
TEST(PlanValidate, ProblemsNameStepAxisAndLimit) {
  auto stand = example_stand();
  stand.table.axes[1].continuous = false;
  stand.table.axes[1].min_deg = -100.0;
  stand.table.axes[1].max_deg = 100.0;
  stand.table.axes[0].rate.reset();  // the outer axis has no rate register
  const std::string text = std::string("name = \"v\"\n") +
                           "[[step]]\nangles_deg = {outer = 0, innr = 0}\n" +     // line 2
                           "[[step]]\nangles_deg = {outer = 0, inner = 120}\n" +  // line 4
                           "[[step]]\nangles_deg = {outer = 0}\nrate_dps = {inner = 500}\n"
                           "revolutions = 1\n" +  // line 6
                           "[[step]]\nangles_deg = {inner = 0}\nrate_dps = {outer = 10}\n"
                           "revolutions = 1\n";  // line 10
  const auto problems =
      calstand::plans::validate_plan_against_stand(parse_plan(text, "v.toml"), stand);
  std::vector<std::string> got;
  for (const auto& e : problems) got.push_back(e.what());
  const std::vector<std::string> want = {
      "v.toml:2: step[1].angles_deg.innr: the stand has no axis \"innr\" (it has outer, inner)",
      "v.toml:2: step[1].angles_deg: the angle of axis \"inner\" is missing",
      "v.toml:6: step[3].rate_dps.inner: 500°/s exceeds max_rate_dps 200°/s",
      "v.toml:10: step[4].rate_dps.outer: axis \"outer\" has no rate register",
  };
  EXPECT_EQ(got, want);
}

TEST(PlanParse, EveryMutationOfAShippedPlanIsParsedOrLocated) {
  const std::string path = std::string(CALSTAND_SOURCE_DIR) + "/plans/demo.toml";
  const std::string text = calstand::config::read_text_file(path);
  std::vector<std::string> lines;
  std::stringstream in(text);
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  const auto stand = example_stand();
  for (size_t i = 0; i < lines.size(); ++i) {
    const auto eq = lines[i].find(" = ");
    if (eq == std::string::npos || lines[i][0] == '#') continue;
    for (const char* v : {"\"x\"", "{}", "{nope = 1}", "-1", "0", "1e300", "[1]"}) {
      auto ls = lines;
      ls[i] = lines[i].substr(0, eq) + " = " + v;
      std::string t;
      for (const auto& l : ls) t += l + "\n";
      try {
        const auto p = parse_plan(t, "m.toml");
        for (const auto& e : calstand::plans::validate_plan_against_stand(p, stand))
          EXPECT_GT(e.line(), 0) << e.what();
      } catch (const LocatedError& e) {
        EXPECT_GT(e.line(), 0) << e.what();
      } catch (const std::exception& e) {
        ADD_FAILURE() << "line " << i + 1 << " = " << v << ": not a LocatedError: " << e.what();
      }
    }
  }
}
