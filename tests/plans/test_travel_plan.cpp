// Travel planning (planning/travel_plan.hpp) against independent constructions: the spin's angle
// from integrating its rate profile step by step, the least-motion choice of equivalents from
// an exhaustive search over every k·360° combination, and the limits from the axes
// themselves. Refusals name the step, the axis and the angle.

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>

#include "planning/travel_plan.hpp"

namespace calstand::plans {
namespace {

TravelAxis limited(const std::string& name, double lo, double hi, double rate = 60.0,
                   double accel = 120.0) {
  return TravelAxis{name, lo, hi, false, rate, accel};
}

TravelStep static_at(std::vector<std::optional<double>> angles, int line = 1) {
  TravelStep s;
  s.kind = StepKind::static_step;
  s.angles_deg = std::move(angles);
  s.settle_s = 0.5;
  s.dwell_s = 1.0;
  s.line = line;
  return s;
}

TravelStep spin(int axis, double rate_dps, double revolutions,
                std::vector<std::optional<double>> angles, int line = 1) {
  TravelStep s;
  s.kind = StepKind::rate_step;
  s.angles_deg = std::move(angles);
  s.rate_axis = axis;
  s.rate_dps = rate_dps;
  s.revolutions = revolutions;
  s.settle_s = 1.0;
  s.line = line;
  return s;
}

// The spin's angle by integrating its profile at 0.1 ms: ramp at a, hold the rate for the
// settling, the margin and the revolutions' time, brake at a.
double integrated_spin_deg(double rate, double revs, double settle, double a, double margin) {
  const double v = std::abs(rate), dt = 1e-4;
  const double hold_s = settle + margin + revs * 360.0 / v;
  double angle = 0.0, vel = 0.0, held = 0.0;
  int phase = 0;  // 0 ramp, 1 hold, 2 brake
  while (phase < 3) {
    if (phase == 0) {
      vel = std::min(v, vel + a * dt);
      if (vel >= v) phase = 1;
    } else if (phase == 1) {
      held += dt;
      if (held >= hold_s) phase = 2;
    } else {
      vel = std::max(0.0, vel - a * dt);
      if (vel == 0.0) phase = 3;
    }
    angle += vel * dt;
  }
  return std::copysign(angle, rate);
}

TEST(TravelPlan, SpinTravelIsTheIntegratedProfile) {
  for (double rate : {30.0, -60.0, 120.0})
    for (double revs : {1.0, 2.0}) {
      const double expect = integrated_spin_deg(rate, revs, 1.0, 90.0, 0.5);
      // The integration's error: one step of the fastest motion at each phase change.
      EXPECT_NEAR(spin_travel_deg(rate, revs, 1.0, 90.0, 0.5), expect, 4 * std::abs(rate) * 1e-4)
          << rate << " " << revs;
    }
}

TEST(TravelPlan, MoveDurationIsTrapezoidOrTriangle) {
  // 300° at 100°/s and 200°/s²: accelerate 0.5 s (25°), cruise 2.5 s, brake 0.5 s.
  EXPECT_NEAR(move_duration_s(300.0, 100.0, 200.0), 3.5, 1e-12);
  // 20°: never reaches 100°/s; 2·√(20/200).
  EXPECT_NEAR(move_duration_s(-20.0, 100.0, 200.0), 2.0 * std::sqrt(0.1), 1e-12);
  EXPECT_EQ(move_duration_s(0.0, 100.0, 200.0), 0.0);
}

// The smallest total motion over every choice of equivalents, by brute force (for checking
// the dynamic programme): each step's target may be any k·360° equivalent within ±4 turns;
// an open spin start also either end of the window that fits the spin.
double brute_force_cost(const TravelRequest& r, int axis) {
  const TravelAxis& ax = r.axes[static_cast<size_t>(axis)];
  double best = std::numeric_limits<double>::infinity();
  std::function<void(size_t, double, double)> go = [&](size_t i, double at, double cost) {
    if (cost >= best) return;
    if (i == r.steps.size()) {
      best = cost;
      return;
    }
    const TravelStep& s = r.steps[i];
    const bool spins = s.kind == StepKind::rate_step && s.rate_axis == axis;
    const double d = spins ? spin_travel_deg(s.rate_dps, s.revolutions, s.settle_s,
                                             ax.max_accel_dps2, r.options.rate_margin_s)
                           : 0.0;
    const std::optional<double> given = s.angles_deg[static_cast<size_t>(axis)];
    if (!given && !spins) return go(i + 1, at, cost);
    const double base = given ? *given : at;
    std::vector<double> starts;
    for (int k = -4; k <= 4; ++k) starts.push_back(base + 360.0 * k);
    if (!given) {
      starts.push_back(ax.min_deg - std::min(0.0, d));
      starts.push_back(ax.max_deg - std::max(0.0, d));
    }
    for (const double x : starts) {
      const double lo = std::min(x, x + d), hi = std::max(x, x + d);
      if (lo < ax.min_deg - 1e-9 || hi > ax.max_deg + 1e-9) continue;
      go(i + 1, x + d, cost + std::abs(x - at));
    }
  };
  go(0, r.start_deg[static_cast<size_t>(axis)], 0.0);
  return best;
}

void expect_inside(const TravelPlan& p, const TravelRequest& r) {
  ASSERT_TRUE(p.ok()) << p.refusal->error.what();
  for (size_t i = static_cast<size_t>(r.first_step); i < p.steps.size(); ++i)
    for (size_t a = 0; a < r.axes.size(); ++a) {
      if (r.axes[a].continuous) continue;
      EXPECT_GE(p.steps[i].low_deg[a], r.axes[a].min_deg - 1e-9) << "step " << i << " axis " << a;
      EXPECT_LE(p.steps[i].high_deg[a], r.axes[a].max_deg + 1e-9) << "step " << i << " axis " << a;
    }
}

double planned_cost(const TravelPlan& p, const TravelRequest& r, size_t axis) {
  double at = r.start_deg[axis], cost = 0.0;
  for (const StepTravel& s : p.steps) {
    if (s.target_deg.empty()) continue;
    if (s.target_deg[axis]) cost += std::abs(*s.target_deg[axis] - at);
    at = s.end_deg[axis];
  }
  return cost;
}

// The plan of the motion-envelope issue: yaw spins of +1, −1, +2, −2 revolutions from 300°
// on an axis limited to ±720°. Followed blindly (each spin from where the last one ended) it
// reaches 1,154°; planned, every spin fits and the motion is the least possible.
TEST(TravelPlan, SpinsThatAddUpFitWithTheLeastMotion) {
  TravelRequest r;
  r.source_name = "yaw.toml";
  r.axes = {limited("yaw", -720, 720)};
  r.start_deg = {0.0};
  r.steps = {static_at({300.0}, 3), spin(0, 60, 1, {std::nullopt}, 6),
             spin(0, -60, 1, {std::nullopt}, 10), spin(0, 60, 2, {std::nullopt}, 14),
             spin(0, -60, 2, {std::nullopt}, 18)};
  const TravelPlan p = plan_travel(r);
  expect_inside(p, r);
  EXPECT_NEAR(planned_cost(p, r, 0), brute_force_cost(r, 0), 1e-6);
  // Blindly the +2 turns spin would start near 300° and end beyond 1,000°.
  EXPECT_GT(300.0 + spin_travel_deg(60, 2, 1.0, 120, 1.0), 720.0);
  // The spin's start for an axis the step leaves out is explicit: the engine moves there.
  for (size_t i = 1; i < p.steps.size(); ++i) {
    ASSERT_TRUE(p.steps[i].target_deg[0].has_value());
    EXPECT_EQ(p.steps[i].spin_axis, 0);
    EXPECT_NEAR(p.steps[i].end_deg[0] - *p.steps[i].target_deg[0], p.steps[i].spin_deg, 1e-9);
  }
}

TEST(TravelPlan, LeastMotionMatchesExhaustiveSearchOnMixedPlans) {
  // Two limited axes, statics and spins in both directions, several travel widths.
  for (double span : {360.0, 800.0, 1440.0, 2000.0}) {
    TravelRequest r;
    r.source_name = "mixed.toml";
    r.axes = {limited("a", -span / 2, span / 2), limited("b", -span / 3, 2 * span / 3, 90, 300)};
    r.start_deg = {10.0, -5.0};
    r.steps = {static_at({170.0, 200.0}),           static_at({-170.0, 90.0}),
               spin(1, 45, 1, {0.0, std::nullopt}), static_at({90.0, 300.0}),
               spin(1, -45, 1, {180.0, 30.0}),      static_at({0.0, 0.0})};
    if (span >= 1440.0) r.steps.push_back(spin(0, -30, 2, {std::nullopt, 10.0}));
    const TravelPlan p = plan_travel(r);
    const bool feasible_b = brute_force_cost(r, 1) < std::numeric_limits<double>::infinity();
    const bool feasible_a = brute_force_cost(r, 0) < std::numeric_limits<double>::infinity();
    ASSERT_EQ(p.ok(), feasible_a && feasible_b) << span;
    if (!p.ok()) continue;
    expect_inside(p, r);
    for (size_t a = 0; a < 2; ++a)
      EXPECT_NEAR(planned_cost(p, r, a), brute_force_cost(r, static_cast<int>(a)), 1e-6)
          << "span " << span << " axis " << a;
  }
}

TEST(TravelPlan, OneRevolutionFromNearTheLimitStartsOneTurnBack) {
  // The second case: one revolution of roll from 315° on ±720° ended past 720° when
  // spun from there; the planner starts it at 315° − 360°.
  TravelRequest r;
  r.source_name = "roll.toml";
  r.axes = {limited("roll", -720, 720)};
  r.start_deg = {315.0};
  r.steps = {spin(0, 90, 1, {315.0})};
  const TravelPlan p = plan_travel(r);
  expect_inside(p, r);
  EXPECT_NEAR(*p.steps[0].target_deg[0], -45.0, 1e-9);
  EXPECT_GT(315.0 + p.steps[0].spin_deg, 720.0);  // where it would have gone
}

TEST(TravelPlan, StaticTargetTakesTheEquivalentInsideTheLimits) {
  TravelRequest r;
  r.source_name = "p.toml";
  r.axes = {limited("tilt", -90, 90)};
  r.start_deg = {0.0};
  r.steps = {static_at({300.0})};
  const TravelPlan p = plan_travel(r);
  ASSERT_TRUE(p.ok());
  EXPECT_NEAR(*p.steps[0].target_deg[0], -60.0, 1e-9);
}

TEST(TravelPlan, StaticTargetWithoutEquivalentIsRefusedNamingStepAxisAngle) {
  TravelRequest r;
  r.source_name = "p.toml";
  r.axes = {limited("outer", -180, 180), limited("tilt", -90, 90)};
  r.start_deg = {0.0, 0.0};
  r.steps = {static_at({0.0, 30.0}, 4), static_at({0.0, 200.0}, 7)};
  const TravelPlan p = plan_travel(r);
  ASSERT_FALSE(p.ok());
  EXPECT_EQ(p.refusal->step, 1);
  EXPECT_EQ(p.refusal->axis, 1);
  EXPECT_NEAR(p.refusal->angle_deg, -160.0, 1e-9);  // 200 − 360: the nearest, 70° short
  EXPECT_EQ(p.refusal->error.line(), 7);
  EXPECT_EQ(p.refusal->error.key(), "step[2].angles_deg.tilt");
  const std::string what = p.refusal->error.what();
  EXPECT_NE(what.find("axis tilt"), std::string::npos) << what;
  EXPECT_NE(what.find("-160"), std::string::npos) << what;
}

TEST(TravelPlan, SpinLongerThanTheTravelIsRefusedNamingTheAngle) {
  TravelRequest r;
  r.source_name = "p.toml";
  r.axes = {limited("yaw", -720, 720)};
  r.start_deg = {0.0};
  r.steps = {spin(0, 60, 4, {0.0}, 9)};  // 1,440° of revolutions alone
  const TravelPlan p = plan_travel(r);
  ASSERT_FALSE(p.ok());
  EXPECT_EQ(p.refusal->error.key(), "step[1].rate_dps.yaw");
  EXPECT_EQ(p.refusal->error.line(), 9);
  const double d = spin_travel_deg(60, 4, 1.0, 120, 1.0);
  // The best start still reaches past a limit by d − 1440 at least.
  EXPECT_GT(std::abs(p.refusal->angle_deg), 720.0);
  EXPECT_NE(std::string(p.refusal->error.what()).find("more than the whole travel"),
            std::string::npos);
  EXPECT_GT(d, 1440.0);
}

TEST(TravelPlan, SpinThatFitsOnlyFromAnotherStartThanTheGivenOneIsRefused) {
  // 500° of travel, a given start of 0° and its equivalents: 0 + 400° of spin is past 250°.
  TravelRequest r;
  r.source_name = "p.toml";
  r.axes = {limited("yaw", -250, 250)};
  r.start_deg = {0.0};
  r.steps = {spin(0, 30, 1, {0.0})};  // 360 + 7.5 + 60 = 427.5°
  const TravelPlan p = plan_travel(r);
  ASSERT_FALSE(p.ok());
  // The equivalent that sticks out least is −360° (110° short of min_deg), not 0° (whose
  // spin ends 177.5° past max_deg).
  EXPECT_NEAR(p.refusal->angle_deg, -360.0, 1e-9);
  EXPECT_NE(std::string(p.refusal->error.what()).find("beyond min_deg -250"), std::string::npos)
      << p.refusal->error.what();
}

// A spin with an open start whose window is narrower than a turn: no equivalent of where the
// axis is may fall in it; the window's nearest end does.
TEST(TravelPlan, OpenSpinStartTakesTheWindowWhenNoEquivalentFits) {
  TravelRequest r;
  r.source_name = "p.toml";
  r.axes = {limited("yaw", -720, 720)};
  const double d = spin_travel_deg(60, 3, 1.0, 120, 1.0);  // 1,230°: a window of 210°
  ASSERT_NEAR(d, 1230.0, 1e-9);
  r.steps = {spin(0, 60, 3, {std::nullopt})};
  r.start_deg = {-60.0};  // −420 and −780 miss [−720, −510]
  const TravelPlan p = plan_travel(r);
  expect_inside(p, r);
  EXPECT_NEAR(*p.steps[0].target_deg[0], 720.0 - d, 1e-9);
  r.start_deg = {-600.0};  // inside the window already: it starts where it is
  EXPECT_NEAR(*plan_travel(r).steps[0].target_deg[0], -600.0, 1e-9);
  r.start_deg = {120.0};  // 120 − 720 = −600 is inside, −510 (the window's end) is nearer
  EXPECT_NEAR(*plan_travel(r).steps[0].target_deg[0], -510.0, 1e-9);
  // With a static step before it, the two choices together: the least total motion.
  r.start_deg = {0.0};
  r.steps.insert(r.steps.begin(), static_at({100.0}));
  const TravelPlan q = plan_travel(r);
  expect_inside(q, r);
  EXPECT_NEAR(planned_cost(q, r, 0), brute_force_cost(r, 0), 1e-9);
}

TEST(TravelPlan, ContinuousAxisTakesTheNearestEquivalentAndHasNoLimits) {
  TravelRequest r;
  r.source_name = "p.toml";
  r.axes = {TravelAxis{"roll", 0, 0, true, 100, 100}};
  r.start_deg = {710.0};
  r.steps = {static_at({0.0}), spin(0, 100, 10, {std::nullopt}), static_at({90.0})};
  const TravelPlan p = plan_travel(r);
  ASSERT_TRUE(p.ok());
  EXPECT_NEAR(*p.steps[0].target_deg[0], 720.0, 1e-9);
  EXPECT_FALSE(p.steps[1].target_deg[0].has_value());  // the spin starts where the axis is
  const double end = 720.0 + spin_travel_deg(100, 10, 1.0, 100, 1.0);
  EXPECT_NEAR(p.steps[1].end_deg[0], end, 1e-9);
  EXPECT_LE(std::abs(*p.steps[2].target_deg[0] - end), 180.0);
  EXPECT_NEAR(std::remainder(*p.steps[2].target_deg[0] - 90.0, 360.0), 0.0, 1e-9);
}

TEST(TravelPlan, ResumePlansOnlyTheStepsLeftFromWhereTheTableStands) {
  TravelRequest r;
  r.source_name = "p.toml";
  r.axes = {limited("yaw", -720, 720)};
  r.steps = {static_at({0.0}), spin(0, 60, 1, {std::nullopt}), spin(0, 60, 1, {std::nullopt})};
  r.start_deg = {650.0};  // an interrupted run left the table near the end of its travel
  r.first_step = 2;
  const TravelPlan p = plan_travel(r);
  expect_inside(p, r);
  EXPECT_TRUE(p.steps[0].target_deg.empty());
  EXPECT_TRUE(p.steps[1].target_deg.empty());
  ASSERT_TRUE(p.steps[2].target_deg[0].has_value());
  // The spin needs a start within [−720°, 720° − 510°]: its upper end is the least motion.
  EXPECT_NEAR(*p.steps[2].target_deg[0], 720.0 - spin_travel_deg(60, 1, 1.0, 120, 1.0), 1e-9);
}

TEST(TravelPlan, DurationCountsMovesSettlingAcquisitionAndSpins) {
  TravelRequest r;
  r.source_name = "p.toml";
  r.axes = {limited("yaw", -720, 720, 60, 120)};
  r.start_deg = {0.0};
  r.steps = {static_at({90.0}), spin(0, 60, 1, {90.0})};
  const TravelPlan p = plan_travel(r);
  ASSERT_TRUE(p.ok());
  const double s1 = move_duration_s(90.0, 60, 120) + 0.5 + 1.0;
  const double s2 = 1.0 + 2 * 60.0 / 120.0 + 360.0 / 60.0;
  EXPECT_NEAR(p.steps[0].duration_s, s1, 1e-9);
  EXPECT_NEAR(p.steps[1].duration_s, s2, 1e-9);
  EXPECT_NEAR(p.duration_s, s1 + s2, 1e-9);
}

}  // namespace
}  // namespace calstand::plans
