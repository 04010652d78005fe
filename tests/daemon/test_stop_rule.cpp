// The order-aware early-stop rule (session/stop_rule.hpp) and the adaptive dwell's stopping
// test (session/adaptive_dwell.hpp), as pure functions: no stand, no clock.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "session/adaptive_dwell.hpp"
#include "session/stop_rule.hpp"

namespace calstand::daemon {
namespace {

ProgramStep step(ProgramStep::Kind kind, bool allan = false) {
  ProgramStep s;
  s.kind = kind;
  s.allan_record = allan;
  return s;
}

const ProgramStep kStatic = step(ProgramStep::Kind::static_step);
const ProgramStep kPrompt = step(ProgramStep::Kind::prompt_step);
const ProgramStep kRate = step(ProgramStep::Kind::rate_step);
const ProgramStep kAllan = step(ProgramStep::Kind::static_step, true);

TEST(StopRule, WhichTriadsAStepInforms) {
  EXPECT_TRUE(step_triads(kStatic, true, true).accelerometer);
  EXPECT_FALSE(step_triads(kStatic, true, true).gyroscope);
  EXPECT_TRUE(step_triads(kPrompt, true, false).accelerometer);
  EXPECT_TRUE(step_triads(kRate, true, true).gyroscope);
  EXPECT_FALSE(step_triads(kRate, true, true).accelerometer);
  EXPECT_FALSE(step_triads(kRate, true, false).any());  // an accelerometer-only plan's spin
  EXPECT_FALSE(step_triads(kAllan, true, true).any());
  // A gyroscope-only plan calibrates from its static steps' Earth rate too.
  EXPECT_TRUE(step_triads(kStatic, false, true).gyroscope);
}

TEST(StopRule, NothingIsSkippedWithoutTargets) {
  const TriadProgress none{true, false, false};
  for (const auto* s : {&kStatic, &kRate, &kAllan})
    EXPECT_FALSE(skip_step(step_triads(*s, true, true), none, none));
}

TEST(StopRule, StaticStepsRunWhileTheAccelerometerIsUnmet) {
  const TriadProgress acc_unmet{true, true, false}, gyro_met{true, true, true};
  const auto informs = step_triads(kStatic, true, true);
  EXPECT_FALSE(skip_step(informs, acc_unmet, gyro_met));
  EXPECT_TRUE(skip_step(step_triads(kRate, true, true), acc_unmet, gyro_met));
  EXPECT_FALSE(skip_step(step_triads(kAllan, true, true), acc_unmet, gyro_met));
}

TEST(StopRule, RateStepsRunWhileTheGyroscopeIsUnmet) {
  const TriadProgress acc_met{true, true, true}, gyro_unmet{true, true, false};
  EXPECT_FALSE(skip_step(step_triads(kRate, true, true), acc_met, gyro_unmet));
  EXPECT_TRUE(skip_step(step_triads(kStatic, true, true), acc_met, gyro_unmet));
  EXPECT_TRUE(skip_step(step_triads(kPrompt, true, true), acc_met, gyro_unmet));
}

TEST(StopRule, ATriadWithoutTargetsIsNeverStarved) {
  // Both calibrated, only the accelerometer targeted and met: its steps go, every rate step
  // stays (the gyroscope has no targets, so it never counts as met), and so does a recording.
  const TriadProgress acc_met{true, true, true}, gyro_free{true, false, false};
  EXPECT_TRUE(skip_step(step_triads(kStatic, true, true), acc_met, gyro_free));
  EXPECT_FALSE(skip_step(step_triads(kRate, true, true), acc_met, gyro_free));
  EXPECT_TRUE(skip_step(step_triads(kAllan, true, true), acc_met, gyro_free));
  // The other way round.
  const TriadProgress acc_free{true, false, false}, gyro_met{true, true, true};
  EXPECT_FALSE(skip_step(step_triads(kStatic, true, true), acc_free, gyro_met));
  EXPECT_TRUE(skip_step(step_triads(kRate, true, true), acc_free, gyro_met));
}

TEST(StopRule, EverythingGoesOnceEveryTargetedTriadIsMet) {
  const TriadProgress met{true, true, true};
  for (const auto* s : {&kStatic, &kPrompt, &kRate, &kAllan})
    EXPECT_TRUE(skip_step(step_triads(*s, true, true), met, met));
  // An accelerometer-only plan: its spins inform nothing and go with the rest.
  const TriadProgress off{false, false, false};
  EXPECT_TRUE(skip_step(step_triads(kRate, true, false), met, off));
  EXPECT_TRUE(skip_step(step_triads(kStatic, true, false), met, off));
}

TEST(StopRule, TargetsOfATriadThePlanDoesNotCalibrateCountForNothing) {
  // Parsing refuses them; if one slipped through it must not skip the other triad's steps.
  const TriadProgress acc_unmet{true, true, false}, gyro_uncalibrated{false, true, true};
  EXPECT_FALSE(skip_step(step_triads(kStatic, true, false), acc_unmet, gyro_uncalibrated));
  EXPECT_FALSE(skip_step(step_triads(kAllan, true, false), acc_unmet, gyro_uncalibrated));
}

// A dwell of white samples: sd per sample `sd`, n samples.
DwellMoments white_dwell(int n, double sd_acc, double sd_gyro, unsigned seed = 7) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> z;
  DwellMoments m;
  for (int i = 0; i < n; ++i)
    m.add(Eigen::Vector3d(0.1 + sd_acc * z(rng), -0.2 + sd_acc * z(rng), 9.8 + sd_acc * z(rng)),
          Eigen::Vector3d(sd_gyro * z(rng), sd_gyro * z(rng), 7e-5 + sd_gyro * z(rng)));
  return m;
}

TEST(AdaptiveDwell, SigmaOfTheMeanIsTheScatterOverRootN) {
  const DwellMoments m = white_dwell(10000, 0.02, 3e-3);
  // sd/√n = 2e-4 and 3e-5; the sample sd of 10⁴ draws is within 3 % (≈ 4σ of 1/√(2n)).
  for (int j = 0; j < 3; ++j) {
    EXPECT_NEAR(m.acc_sigma_of_mean()(j), 2e-4, 6e-6);
    EXPECT_NEAR(m.gyro_sigma_of_mean()(j), 3e-5, 9e-7);
  }
  DwellMoments one;
  one.add(Eigen::Vector3d::Ones(), Eigen::Vector3d::Ones());
  EXPECT_EQ(one.acc_sigma_of_mean(), Eigen::Vector3d::Zero());
}

TEST(AdaptiveDwell, EndsOnceEveryTargetedAxisIsBelowItsTarget) {
  plans::DwellTarget t;
  t.acc_mps2 = 3e-4;
  t.min_s = 1.0;
  const DwellMoments m = white_dwell(10000, 0.02, 3e-3);  // σ of the mean 2e-4, 3e-5
  EXPECT_TRUE(dwell_target_reached(t, m, 10.0, {}));
  t.acc_mps2 = 1.5e-4;
  EXPECT_FALSE(dwell_target_reached(t, m, 10.0, {}));
  t.acc_mps2 = 3e-4;
  t.gyro_radps = 2e-5;  // the gyroscope not yet
  EXPECT_FALSE(dwell_target_reached(t, m, 10.0, {}));
  t.gyro_radps = 4e-5;
  EXPECT_TRUE(dwell_target_reached(t, m, 10.0, {}));
}

TEST(AdaptiveDwell, NeedsTheMinimumTimeAndSampleCount) {
  plans::DwellTarget t;
  t.acc_mps2 = 1.0;  // met by any scatter
  t.min_s = 2.0;
  EXPECT_FALSE(dwell_target_reached(t, white_dwell(5000, 0.02, 3e-3), 1.9, {}));
  EXPECT_TRUE(dwell_target_reached(t, white_dwell(5000, 0.02, 3e-3), 2.0, {}));
  // A handful of samples that happened to scatter little is not trusted, however long.
  EXPECT_FALSE(
      dwell_target_reached(t, white_dwell(plans::kMinDwellSamples - 1, 0.02, 3e-3), 60.0, {}));
  EXPECT_TRUE(dwell_target_reached(t, white_dwell(plans::kMinDwellSamples, 0.02, 3e-3), 60.0, {}));
}

TEST(AdaptiveDwell, AStatedDensityAboveTheScatterLengthensTheDwell) {
  plans::DwellTarget t;
  t.acc_mps2 = 3e-4;
  const DwellMoments m = white_dwell(10000, 0.02, 3e-3);  // scatter: 2e-4
  // N = 1.2e-3 m/s²/√Hz: N/√T = 3.8e-4 at 10 s (not yet), 2.7e-4 at 20 s.
  const WhiteDensities white{1.2e-3, 0.0};
  EXPECT_FALSE(dwell_target_reached(t, m, 10.0, white));
  EXPECT_TRUE(dwell_target_reached(t, m, 20.0, white));
}

TEST(AdaptiveDwell, NoTargetNeverEnds) {
  const plans::DwellTarget t;  // neither target: the parser refuses it; never end early
  EXPECT_FALSE(dwell_target_reached(t, white_dwell(10000, 0.02, 3e-3), 10.0, {}));
}

}  // namespace
}  // namespace calstand::daemon
