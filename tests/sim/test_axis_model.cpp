// The simulated drive: trapezoidal moves within the rate and acceleration limits, settling
// into in_position, the stand-angle error model, rate mode, stop and the injected faults.
// Simulated time only (the model is stepped by hand): no wall clock.

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "sim_stand/axis_model.hpp"

namespace calstand::sim {
namespace {

constexpr double kDt = 1e-3;

AxisParams plain() {
  AxisParams p;
  p.name = "a";
  p.min_deg = -10.0;
  p.max_deg = 340.0;  // span < 360°, not continuous: moves go the way they are told
  p.max_rate_dps = 100.0;
  p.max_accel_dps2 = 200.0;
  p.settle_overshoot_deg = 0.0;
  return p;
}

// Steps until in_position or the limit; returns the simulated time taken.
double run_until_in_position(AxisModel& a, double limit_s = 60.0) {
  double t = 0;
  while (!a.in_position() && t < limit_s) {
    a.step(kDt);
    t += kDt;
  }
  return t;
}

TEST(AxisModel, TrapezoidRespectsLimitsAndTakesTheTextbookTime) {
  AxisModel a(plain(), 1, 0);
  ASSERT_TRUE(a.command_move(300.0));
  double t = 0, v_prev = 0, v_max = 0, acc_max = 0;
  while (!a.in_position() && t < 60) {
    a.step(kDt);
    t += kDt;
    const double v = a.true_rate_dps();
    v_max = std::max(v_max, std::abs(v));
    acc_max = std::max(acc_max, std::abs(v - v_prev) / kDt);
    v_prev = v;
  }
  // D = 300°, v = 100°/s, a = 200°/s²: cruise phase, t = D/v + v/a = 3.5 s. The discrete
  // profile may lose a few steps at the corners: 20 ms.
  EXPECT_NEAR(t, 3.5, 0.02);
  EXPECT_LE(v_max, 100.0 + 1e-9);
  EXPECT_LE(acc_max, 200.0 * (1 + 1e-9));
  EXPECT_NEAR(a.true_angle_deg(), 300.0, 1e-9);  // no bias or ring configured
}

TEST(AxisModel, ShortMoveIsTriangular) {
  AxisModel a(plain(), 1, 0);
  ASSERT_TRUE(a.command_move(50.0));
  // v²/a = 50° ≥ D: never reaches v_max, t = 2 √(D/a) = 1 s.
  EXPECT_NEAR(run_until_in_position(a), 1.0, 0.02);
}

TEST(AxisModel, RingsThenReportsInPositionInsideTheTolerance) {
  AxisParams p = plain();
  p.settle_overshoot_deg = 0.05;
  p.settle_tau_s = 0.2;
  p.position_tolerance_deg = 0.001;
  AxisModel a(p, 1, 0);
  ASSERT_TRUE(a.command_move(50.0));
  run_until_in_position(a);
  // The envelope 0.05 e^(−t/0.2) drops below 0.001 after 0.2 ln 50 = 0.78 s past the profile.
  EXPECT_TRUE(a.in_position());
  EXPECT_LE(std::abs(a.true_angle_deg() - 50.0), 0.001 + 1e-12);
  // During the ring the axis was visibly off: the first step after the profile.
  AxisModel b(p, 1, 0);
  b.command_move(50.0);
  while (b.mode() != AxisModel::Mode::hold) b.step(kDt);
  EXPECT_NEAR(b.true_angle_deg() - 50.0, 0.05, 1e-12);
  EXPECT_FALSE(b.in_position());
}

TEST(AxisModel, TrueAngleIsCommandedPlusBiasPlusOneRandomDrawPerMove) {
  AxisParams p = plain();
  p.bias_deg = 40.0 / 3600;
  p.random_deg = 15.0 / 3600;
  AxisModel a(p, 7, 0);
  const int n = 400;
  double sum = 0, sum2 = 0;
  for (int i = 0; i < n; ++i) {
    const double cmd = (i % 2) ? 10.0 : 20.0;
    ASSERT_TRUE(a.command_move(cmd));
    run_until_in_position(a);
    const double err = a.true_angle_deg() - cmd;
    sum += err;
    sum2 += err * err;
  }
  const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
  // Mean of n draws: σ/√n = 0.75″ → 4σ = 3″. Sample σ: relative error 1/√(2n) = 3.5 % → 4σ = 14 %.
  EXPECT_NEAR(mean * 3600, 40.0, 3.0);
  EXPECT_NEAR(sd * 3600, 15.0, 15.0 * 0.14);
}

TEST(AxisModel, EncoderIsTrueAnglePlusNoise) {
  AxisParams p = plain();
  p.bias_deg = 0.01;
  p.encoder_noise_deg = 2.0 / 3600;
  AxisModel a(p, 3, 0);
  const int n = 2000;
  double sum = 0, sum2 = 0;
  for (int i = 0; i < n; ++i) {
    const double e = a.encoder_deg() - a.true_angle_deg();
    sum += e;
    sum2 += e * e;
  }
  // Mean: 4 σ/√n = 0.18″; σ: 4/√(2n) = 6.3 %.
  EXPECT_NEAR(sum / n * 3600, 0.0, 0.18);
  EXPECT_NEAR(std::sqrt(sum2 / n) * 3600, 2.0, 2.0 * 0.063);
}

TEST(AxisModel, ContinuousAxisWrapsTheEncoderAndTakesTheShortWay) {
  AxisParams p = plain();
  p.continuous = true;
  p.encoder_modulo_deg = 360.0;
  AxisModel a(p, 1, 0);
  ASSERT_TRUE(a.command_rate(90.0));
  for (int i = 0; i < 5000; ++i) a.step(kDt);  // ~ 1.2 turns
  EXPECT_GT(a.true_angle_deg(), 360.0);
  const double enc = a.encoder_deg();
  EXPECT_GE(enc, 0.0);
  EXPECT_LT(enc, 360.0);
  EXPECT_NEAR(enc, a.true_angle_deg() - 360.0, 1e-9);
  a.command_stop();
  run_until_in_position(a);
  const double here = a.true_angle_deg();
  ASSERT_TRUE(a.command_move(std::remainder(here + 10.0, 360.0)));
  run_until_in_position(a);
  EXPECT_NEAR(a.true_angle_deg() - here, 10.0, 1e-9);  // 10° forward, not 350° back
}

TEST(AxisModel, RateModeReportsInPositionOnceAtRate) {
  AxisModel a(plain(), 1, 0);
  ASSERT_TRUE(a.command_rate(60.0));
  EXPECT_FALSE(a.in_position());
  // Ramp: 60 / 200 = 0.3 s.
  EXPECT_NEAR(run_until_in_position(a), 0.3, 0.002);
  EXPECT_NEAR(a.true_rate_dps(), 60.0, 0.01);
  EXPECT_FALSE(a.command_rate(150.0));  // above max_rate_dps: refused, and the drive faults
  EXPECT_TRUE(a.fault());
}

TEST(AxisModel, StopBrakesAndHolds) {
  AxisModel a(plain(), 1, 0);
  a.command_move(300.0);
  for (int i = 0; i < 1000; ++i) a.step(kDt);  // cruising at 100°/s
  a.command_stop();
  run_until_in_position(a);
  // Braking from 100°/s at 200°/s² takes 0.5 s and 25°.
  const double held = a.true_angle_deg();
  EXPECT_LT(held, 300.0);
  for (int i = 0; i < 1000; ++i) a.step(kDt);
  EXPECT_DOUBLE_EQ(a.true_angle_deg(), held);
  EXPECT_TRUE(a.in_position());
}

TEST(AxisModel, InjectedFaultHalfWayThroughTheNthMove) {
  AxisParams p = plain();
  p.fault_on_move = 2;
  AxisModel a(p, 1, 0);
  ASSERT_TRUE(a.command_move(100.0));
  run_until_in_position(a);
  EXPECT_FALSE(a.fault());
  ASSERT_TRUE(a.command_move(0.0));
  while (!a.fault()) a.step(kDt);
  EXPECT_NEAR(a.true_angle_deg(), 50.0, 1.0);  // half-way (within one step of travel)
  // Quick stop at 4a from the cruise rate 100°/s (√(2·200·50) = 141 is above it):
  // 100² / (2·800) = 6.25° more.
  run_until_in_position(a, 5.0);
  while (a.mode() != AxisModel::Mode::hold) a.step(kDt);
  EXPECT_NEAR(a.true_angle_deg(), 50.0 - 6.25, 0.2);
  EXPECT_FALSE(a.in_position());
  EXPECT_FALSE(a.command_move(10.0));  // a faulted drive refuses motion
  a.command_stop();                    // … until stop resets it (no reset code here)
  EXPECT_FALSE(a.fault());
}

TEST(AxisModel, LatchedFaultNeedsTheResetCode) {
  AxisParams p = plain();
  p.fault_needs_reset = true;
  AxisModel a(p, 1, 0);
  a.raise_fault(true);
  EXPECT_TRUE(a.fault());
  EXPECT_TRUE(a.watchdog());
  a.command_stop();
  EXPECT_TRUE(a.fault());  // stop does not clear it
  EXPECT_FALSE(a.command_move(10.0));
  a.command_reset();
  EXPECT_FALSE(a.fault());
  EXPECT_FALSE(a.watchdog());
  EXPECT_TRUE(a.command_move(10.0));
}

TEST(AxisModel, LimitedAxisFaultsWhenASpinPassesItsLimit) {
  AxisParams p = plain();  // travel −10..340°
  AxisModel a(p, 1, 0);
  ASSERT_TRUE(a.command_rate(100.0));
  double t = 0;
  while (!a.fault() && t < 10) {
    a.step(kDt);
    t += kDt;
  }
  ASSERT_TRUE(a.fault());
  // It faults the moment it passes 340° + limit_switch_deg, then quick-stops at 4a:
  // 100² / (2·800) = 6.25° more.
  EXPECT_NEAR(a.true_angle_deg(), 340.0 + p.limit_switch_deg, 0.2);
  while (a.mode() != AxisModel::Mode::hold) a.step(kDt);
  EXPECT_NEAR(a.true_angle_deg(), 340.0 + p.limit_switch_deg + 6.25, 0.3);
}

TEST(AxisModel, SingleTurnTargetOnALimitedAxisLandsWithinTheTravel) {
  AxisParams p = plain();
  p.min_deg = -90.0;
  p.max_deg = 90.0;
  p.encoder_modulo_deg = 360.0;
  AxisModel a(p, 1, 0);
  ASSERT_TRUE(a.command_move(330.0));  // the register counts one turn: 330 is −30°
  run_until_in_position(a);
  EXPECT_NEAR(a.true_angle_deg(), -30.0, 1e-9);
  EXPECT_NEAR(a.encoder_deg(), 330.0, 1e-9);
}

TEST(AxisModel, PowerCycleComesUpHoldingWithoutAFault) {
  AxisParams p = plain();
  p.fault_needs_reset = true;
  AxisModel a(p, 1, 0);
  ASSERT_TRUE(a.command_rate(50.0));
  for (int i = 0; i < 500; ++i) a.step(kDt);
  a.raise_fault(true);
  const double before = a.true_angle_deg();
  a.power_cycle();
  EXPECT_FALSE(a.fault());
  EXPECT_EQ(a.mode(), AxisModel::Mode::hold);
  for (int i = 0; i < 500; ++i) a.step(kDt);
  EXPECT_DOUBLE_EQ(a.true_angle_deg(), before);
}

TEST(AxisModel, NeverInPositionAxisStopsShort) {
  AxisParams p = plain();
  p.never_in_position = true;
  AxisModel a(p, 1, 0);
  ASSERT_TRUE(a.command_move(30.0));
  EXPECT_GE(run_until_in_position(a, 10.0), 10.0);
  EXPECT_FALSE(a.in_position());
  EXPECT_GE(std::abs(a.true_angle_deg() - 30.0), 0.05 - 1e-12);
}

TEST(AxisModel, TargetOutsideLimitsFaults) {
  AxisModel a(plain(), 1, 0);
  EXPECT_FALSE(a.command_move(355.0));
  EXPECT_TRUE(a.fault());
}

}  // namespace
}  // namespace calstand::sim
