// Plan design (planning/plan_design.hpp) and the plan writer (planning/plan_toml.hpp): a designed
// plan is checked here as plan-check checks any plan (check_plan, plan_travel), never by the
// designer's own arithmetic; the command-line acceptance is tests/tools/test_plan_design.py.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "config/load_config.hpp"
#include "config/make_stand_chain.hpp"
#include "config/read_text_file.hpp"
#include "planning/noise_from_config.hpp"
#include "planning/plan_design.hpp"
#include "planning/plan_json.hpp"
#include "planning/plan_toml.hpp"
#include "planning/validate_plan.hpp"
#include "tests/plans/example_stand.hpp"

using namespace calstand;

namespace {

using planning_test::kSrc;

plans::Plan shipped(const std::string& name) {
  const std::string path = kSrc + "/plans/" + name;
  return plans::parse_plan(config::read_text_file(path), path);
}

void expect_same_plan(const plans::Plan& a, const plans::Plan& b) {
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.description, b.description);
  EXPECT_EQ(a.settle_s, b.settle_s);
  EXPECT_EQ(a.dwell_s, b.dwell_s);
  EXPECT_EQ(a.calibrate_accelerometer, b.calibrate_accelerometer);
  EXPECT_EQ(a.calibrate_gyroscope, b.calibrate_gyroscope);
  EXPECT_EQ(a.limits.accelerometer.has_value(), b.limits.accelerometer.has_value());
  if (a.limits.accelerometer && b.limits.accelerometer) {
    EXPECT_EQ(a.limits.accelerometer->bias, b.limits.accelerometer->bias);
    EXPECT_EQ(a.limits.accelerometer->nonorthogonality, b.limits.accelerometer->nonorthogonality);
  }
  EXPECT_EQ(a.stop_early.has_value(), b.stop_early.has_value());
  if (a.stop_early && b.stop_early) {
    EXPECT_EQ(a.stop_early->bias, b.stop_early->bias);
    EXPECT_EQ(a.stop_early->scale_error, b.stop_early->scale_error);
  }
  EXPECT_EQ(a.stop_early_gyroscope.has_value(), b.stop_early_gyroscope.has_value());
  if (a.stop_early_gyroscope && b.stop_early_gyroscope) {
    EXPECT_EQ(a.stop_early_gyroscope->bias, b.stop_early_gyroscope->bias);
    EXPECT_EQ(a.stop_early_gyroscope->nonorthogonality, b.stop_early_gyroscope->nonorthogonality);
  }
  EXPECT_EQ(a.dwell_target.has_value(), b.dwell_target.has_value());
  if (a.dwell_target && b.dwell_target) {
    EXPECT_EQ(a.dwell_target->acc_mps2, b.dwell_target->acc_mps2);
    EXPECT_EQ(a.dwell_target->gyro_radps, b.dwell_target->gyro_radps);
    EXPECT_EQ(a.dwell_target->min_s, b.dwell_target->min_s);
  }
  ASSERT_EQ(a.steps.size(), b.steps.size());
  for (size_t i = 0; i < a.steps.size(); ++i) {
    SCOPED_TRACE("step " + std::to_string(i + 1));
    const auto &x = a.steps[i], &y = b.steps[i];
    EXPECT_EQ(x.kind, y.kind);
    EXPECT_EQ(x.angles_deg, y.angles_deg);
    EXPECT_EQ(x.rate_axis, y.rate_axis);
    EXPECT_EQ(x.rate_dps, y.rate_dps);
    EXPECT_EQ(x.revolutions, y.revolutions);
    EXPECT_EQ(x.prompt, y.prompt);
    EXPECT_EQ(x.mount_ek_deg.has_value(), y.mount_ek_deg.has_value());
    if (x.mount_ek_deg && y.mount_ek_deg) {
      EXPECT_EQ(*x.mount_ek_deg, *y.mount_ek_deg);
    }
    EXPECT_EQ(x.settle_s, y.settle_s);
    EXPECT_EQ(x.dwell_s, y.dwell_s);
    EXPECT_EQ(x.allan_record, y.allan_record);
  }
}

}  // namespace

TEST(PlanToml, EveryShippedPlanReadsBackUnchanged) {
  for (const char* name : {"demo.toml", "quick.toml", "two-axis-24.toml", "rate-two-axis.toml",
                           "rate-two-axis-remount.toml", "six-position.toml"}) {
    SCOPED_TRACE(name);
    const plans::Plan p = shipped(name);
    expect_same_plan(plans::parse_plan(plans::plan_to_toml(p, "a header\n\nof two lines"), name),
                     p);
  }
}

TEST(PlanToml, StopEarlyForBothTriadsAndTheAdaptiveDwellReadBack) {
  const std::string text = R"(name = "adaptive"
dwell_s = 8.0
calibrate = ["accelerometer", "gyroscope"]
dwell_target = {acc_mps2 = 1e-4, gyro_radps = 2.5e-5, min_s = 1.5}
[stop_early]
accelerometer = {bias = 1e-3, nonorthogonality = 2e-4}
gyroscope = {scale_error = 3e-4}
[[step]]
angles_deg = {outer = 0.0, inner = 0.0}
[[step]]
angles_deg = {inner = 0.0}
rate_dps = {outer = 60.0}
revolutions = 1
)";
  const plans::Plan p = plans::parse_plan(text, "adaptive.toml");
  ASSERT_TRUE(p.stop_early_gyroscope && p.dwell_target);
  expect_same_plan(plans::parse_plan(plans::plan_to_toml(p), "again.toml"), p);
}

TEST(PlanToml, WritesWhatTomlCannotTakeBare) {
  plans::Plan p;
  p.name = "quote \" and \\ and\ttab";
  plans::PlanStep s;
  s.angles_deg = {{"axis one", 1e-7}, {"b", 60.0}};
  p.steps.push_back(s);
  const std::string text = plans::plan_to_toml(p);
  EXPECT_NE(text.find("\"axis one\" = 1e-07"), std::string::npos) << text;
  EXPECT_NE(text.find("b = 60.0"), std::string::npos) << text;
  expect_same_plan(plans::parse_plan(text, "x"), p);
}

TEST(PlanDesign, MatchesTheShippedPlansInLessThanSevenTenthsOfTheirTime) {
  const auto stand = planning_test::example_stand();
  const auto chain = config::make_stand_chain(stand);
  const auto noise = plans::noise_densities(stand);
  const plans::Plan acc = shipped("two-axis-24.toml"), gyro = shipped("rate-two-axis.toml");
  const auto acc_check = plans::check_plan(acc, chain, stand.site, noise);
  const auto gyro_check = plans::check_plan(gyro, chain, stand.site, noise);
  plans::DesignRequest r;
  r.noise = noise;
  r.acc_targets = acc_check.accelerometer.sigma;
  r.gyro_targets = gyro_check.gyroscope.sigma;
  r.settle_s = 3.0;
  const auto designed = plans::design_plan(stand, r);
  ASSERT_TRUE(std::holds_alternative<plans::DesignResult>(designed))
      << std::get<plans::DesignFailure>(designed).reason;
  const plans::Plan& p = std::get<plans::DesignResult>(designed).plan;
  EXPECT_TRUE(plans::validate_plan_against_stand(p, stand).empty());
  const auto check = plans::check_plan(p, chain, stand.site, noise);
  ASSERT_TRUE(check.ok());
  for (int k = 0; k < 9; ++k) {
    SCOPED_TRACE(calibration::kParameterNames[k]);
    EXPECT_LE(check.accelerometer.sigma(k), acc_check.accelerometer.sigma(k) * (1 + 1e-9));
    EXPECT_LE(check.gyroscope.sigma(k), gyro_check.gyroscope.sigma(k) * (1 + 1e-9));
  }
  EXPECT_LE(plans::plan_duration_s(p),
            0.7 * (plans::plan_duration_s(acc) + plans::plan_duration_s(gyro)));
  for (const auto& s : p.steps) {
    if (s.kind == plans::StepKind::static_step) {
      EXPECT_GE(p.dwell_for(s), plans::kMinDesignDwellS);
    }
  }
}

TEST(PlanDesign, KeepsLimitedAxesInsideTheirTravel) {
  // The reference stand with cable wraps of ±400° on both axes: statics at equivalents inside,
  // spins only at rates whose spin-up, settling, turn and braking fit 800°.
  auto stand = planning_test::example_stand();
  for (auto& a : stand.table.axes) {
    a.continuous = false;
    a.min_deg = -400.0;
    a.max_deg = 400.0;
  }
  plans::DesignRequest r;
  r.noise = plans::noise_densities(stand);
  r.budget_s = 900.0;
  const auto designed = plans::design_plan(stand, r);
  ASSERT_TRUE(std::holds_alternative<plans::DesignResult>(designed))
      << std::get<plans::DesignFailure>(designed).reason;
  const auto& d = std::get<plans::DesignResult>(designed);
  ASSERT_TRUE(d.travel.ok());
  EXPECT_LE(d.travel.duration_s, 900.0);
  int spins = 0;
  for (const auto& st : d.travel.steps) {
    for (size_t k = 0; k < 2; ++k) {
      EXPECT_GE(st.low_deg[k], -400.0 - 1e-9);
      EXPECT_LE(st.high_deg[k], 400.0 + 1e-9);
    }
    spins += st.spin_axis >= 0;
  }
  EXPECT_GT(spins, 0);
  EXPECT_TRUE(d.check.ok());
}

TEST(PlanDesign, SaysSoWhenTravelLeavesTheGyroscopeUnobservable) {
  // An inner axis of ±100° cannot turn once, and outer spins over 200° of inner angle leave
  // one gyroscope combination unseen: no plan, and the reason names the triad and the rank.
  auto stand = planning_test::example_stand();
  stand.table.axes[1].continuous = false;
  stand.table.axes[1].min_deg = -100.0;
  stand.table.axes[1].max_deg = 100.0;
  plans::DesignRequest r;
  r.noise = plans::noise_densities(stand);
  r.budget_s = 900.0;
  const auto designed = plans::design_plan(stand, r);
  ASSERT_TRUE(std::holds_alternative<plans::DesignFailure>(designed));
  const std::string why = std::get<plans::DesignFailure>(designed).reason;
  EXPECT_NE(why.find("gyroscope"), std::string::npos) << why;
  EXPECT_NE(why.find("rank 8 of 9"), std::string::npos) << why;
}

TEST(PlanDesign, ALongerBudgetNeverGivesALargerWorstSigma) {
  const auto stand = planning_test::example_stand();
  plans::DesignRequest r;
  r.noise = plans::noise_densities(stand);
  double last = INFINITY;
  for (double budget : {300.0, 600.0, 1200.0}) {
    SCOPED_TRACE(budget);
    r.budget_s = budget;
    const auto designed = plans::design_plan(stand, r);
    ASSERT_TRUE(std::holds_alternative<plans::DesignResult>(designed))
        << std::get<plans::DesignFailure>(designed).reason;
    const auto& d = std::get<plans::DesignResult>(designed);
    EXPECT_LE(d.travel.duration_s, budget);
    const double worst = plans::worst_normalised_sigma(d.check, stand);
    EXPECT_DOUBLE_EQ(worst, d.worst_normalised);
    EXPECT_LE(worst, last * (1 + 1e-9));
    last = worst;
  }
}

TEST(PlanDesign, RefusesAStandThatCannotObserveATriad) {
  // One horizontal axis: gravity sweeps one great circle of the body, never all nine terms.
  auto stand = planning_test::example_stand();
  stand.table.axes.resize(1);
  plans::DesignRequest r;
  r.noise = plans::noise_densities(stand);
  r.gyroscope = false;
  r.budget_s = 600.0;
  const auto designed = plans::design_plan(stand, r);
  ASSERT_TRUE(std::holds_alternative<plans::DesignFailure>(designed));
  EXPECT_NE(std::get<plans::DesignFailure>(designed).reason.find("accelerometer"),
            std::string::npos);
}
