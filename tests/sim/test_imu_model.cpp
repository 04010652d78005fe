// The emitted physics (docs/calibration.md): at rest and level the sample means are the truth
// model's (I + M)·x + B with x = A·[0, 0, g] and A·Ω_enu, within the noise of the mean; the white
// noise has the configured density; the stream is a pure function of the seed.

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>

#include "calibration/attitude.hpp"
#include "calibration/reference.hpp"
#include "config/load_config.hpp"
#include "sim_stand/imu_model.hpp"
#include "sim_stand/sim_config.hpp"
#include "sim_stand/table_model.hpp"
#include "tests/sim/sim_toml.hpp"

namespace calstand::sim {
namespace {

using testing::kSimToml;

struct Stats {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  Eigen::Vector3d sd = Eigen::Vector3d::Zero();
};

template <typename F>
Stats collect(int n, F&& sample) {
  Eigen::Vector3d s = Eigen::Vector3d::Zero(), s2 = Eigen::Vector3d::Zero();
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d y = sample();
    s += y;
    s2 += y.cwiseProduct(y);
  }
  Stats st;
  st.mean = s / n;
  st.sd = (s2 / n - st.mean.cwiseProduct(st.mean)).cwiseSqrt();
  return st;
}

TEST(ImuModel, AtRestLevelZUpMeansMatchTheTruthModel) {
  const config::StandConfig stand = config::load_stand_config(kSimToml);
  const SimConfig sim = load_sim_config(kSimToml);
  const double g = calibration::site_gravity_mps2(stand.site);
  const Eigen::Vector3d omega = calibration::earth_rate_enu_radps(stand.site.latitude_deg);
  ImuModel imu(sim, g, omega);
  const Eigen::Matrix3d A = Eigen::Matrix3d::Identity();  // level, body = ENU, z up
  const int n = 20000;                                    // 20 s at 1 kHz
  Eigen::Vector3d acc = Eigen::Vector3d::Zero(), gyro = Eigen::Vector3d::Zero();
  Eigen::Vector3d acc2 = Eigen::Vector3d::Zero();
  for (int i = 0; i < n; ++i) {
    const ImuSample s = imu.next(A, Eigen::Vector3d::Zero());
    EXPECT_EQ(s.index, static_cast<uint64_t>(i));
    acc += s.acc_mps2;
    gyro += s.gyro_radps;
    acc2 += s.acc_mps2.cwiseProduct(s.acc_mps2);
  }
  acc /= n;
  gyro /= n;
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  const Eigen::Vector3d acc_expected =
      (I + sim.accelerometer.M) * Eigen::Vector3d(0, 0, g) + sim.accelerometer.B;
  const Eigen::Vector3d gyro_expected = (I + sim.gyroscope.M) * omega + sim.gyroscope.B;
  // Noise of the mean: white σ/√n per channel, plus the Gauss–Markov bias, which barely moves
  // in 20 s (τ = 300 s) and so shifts the mean by about one draw of σ_bi. 4σ of both.
  auto tol = [&](const TriadTruth& t) {
    const double white_sd = t.white * std::sqrt(sim.imu_rate_hz);
    return 4.0 * std::sqrt(white_sd * white_sd / n + t.bias_instability * t.bias_instability +
                           t.quantization * t.quantization / 12.0 / n);
  };
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(acc[i], acc_expected[i], tol(sim.accelerometer)) << "acc axis " << i;
    EXPECT_NEAR(gyro[i], gyro_expected[i], tol(sim.gyroscope)) << "gyro axis " << i;
  }
  // And the accelerometer z really does read ≈ +g (1.8 % scale error on top): sign check.
  EXPECT_GT(acc.z(), 9.9);
  // Sample σ = density·√rate (quantization adds q²/12, 0.1 % here); relative error of a σ
  // estimate is 1/√(2n) = 0.5 %, 4σ = 2 %, plus the quantization: 3 %.
  const Eigen::Vector3d sd = (acc2 / n - acc.cwiseProduct(acc)).cwiseSqrt();
  const double white_sd = sim.accelerometer.white * std::sqrt(sim.imu_rate_hz);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(sd[i] / white_sd, 1.0, 0.03) << "acc axis " << i;
}

TEST(ImuModel, QuantizesToTheLsb) {
  SimConfig sim;
  sim.accelerometer.quantization = 0.01;
  sim.accelerometer.white = 1e-3;
  ImuModel imu(sim, 9.8, Eigen::Vector3d::Zero());
  for (int i = 0; i < 100; ++i) {
    const Eigen::Vector3d y =
        imu.next(Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero()).acc_mps2;
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(y[k] / 0.01, std::round(y[k] / 0.01), 1e-9);
  }
}

TEST(ImuModel, RandomWalkGrowsLikeTheSquareRootOfTime) {
  SimConfig sim;
  sim.imu_rate_hz = 100;
  sim.gyroscope.random_walk = 1e-3;  // rad/s/√s; no other noise
  // Across many seeds the spread after T s is random_walk·√T.
  const int runs = 300, steps = 400;  // T = 4 s → σ = 2e-3
  double s2 = 0;
  for (int r = 0; r < runs; ++r) {
    sim.seed = static_cast<uint64_t>(r + 1);
    ImuModel imu(sim, 9.8, Eigen::Vector3d::Zero());
    Eigen::Vector3d y;
    for (int i = 0; i < steps; ++i)
      y = imu.next(Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero()).gyro_radps;
    s2 += y.squaredNorm() / 3;
  }
  // 900 squared draws: relative error of σ about 1/√(2·900) = 2.4 %, 4σ ≈ 10 %.
  EXPECT_NEAR(std::sqrt(s2 / runs) / 2e-3, 1.0, 0.10);
}

TEST(ImuModel, SameSeedSameSamplesOtherSeedOtherSamples) {
  const SimConfig base = load_sim_config(kSimToml);
  SimConfig other = base;
  other.seed = base.seed + 1;
  ImuModel a(base, 9.8, {0, 4e-5, 5e-5}), b(base, 9.8, {0, 4e-5, 5e-5}),
      c(other, 9.8, {0, 4e-5, 5e-5});
  bool differs = false;
  for (int i = 0; i < 1000; ++i) {
    const ImuSample sa = a.next(Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero());
    const ImuSample sb = b.next(Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero());
    const ImuSample sc = c.next(Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero());
    ASSERT_EQ(sa.acc_mps2, sb.acc_mps2);
    ASSERT_EQ(sa.gyro_radps, sb.gyro_radps);
    differs = differs || sa.acc_mps2 != sc.acc_mps2;
  }
  EXPECT_TRUE(differs);
}

TEST(TableModel, TrueAttitudeAndRateFromTheStandChain) {
  const config::StandConfig stand = config::load_stand_config(kSimToml);
  const SimConfig sim = load_sim_config(kSimToml);
  TableModel table(stand, sim);
  const int outer = table.axis_index("outer"), inner = table.axis_index("inner");
  ASSERT_TRUE(table.axis(outer).command_move(90.0));
  ASSERT_TRUE(table.axis(inner).command_move(-45.0));
  for (int i = 0; i < 10000 && !(table.axis(0).in_position() && table.axis(1).in_position()); ++i) {
    table.step(1e-3);
  }
  ASSERT_TRUE(table.axis(0).in_position() && table.axis(1).in_position());
  // True angle = commanded + bias + random: the random part is 15″ 1σ, so 6σ + the bias.
  EXPECT_NEAR((table.axis(outer).true_angle_deg() - 90.0) * 3600, 45.0, 90.0);
  EXPECT_NEAR((table.axis(inner).true_angle_deg() + 45.0) * 3600, -38.0, 90.0);
  // The attitude is built from the true angles, A = A_inner(θ_in)·A_outer(θ_out) (base and
  // mount are identity in sim.toml), constructed here independently of the chain.
  const Eigen::Matrix3d expected =
      calibration::rotation_about(stand.table.axes[inner].axis,
                                  table.axis(inner).true_angle_deg() * calibration::kDegToRad)
          .transpose() *
      calibration::rotation_about(stand.table.axes[outer].axis,
                                  table.axis(outer).true_angle_deg() * calibration::kDegToRad)
          .transpose();
  EXPECT_LT((table.true_dcm() - expected).norm(), 1e-12);
  // A rate step about the inner axis: the body rate is the inner axis (in body = carriage
  // frame, the mount being identity) times the rate.
  ASSERT_TRUE(table.axis(inner).command_rate(60.0));
  for (int i = 0; i < 2000; ++i) table.step(1e-3);
  const Eigen::Vector3d w = table.table_rate_body_radps();
  EXPECT_LT((w - 60.0 * calibration::kDegToRad * stand.table.axes[inner].axis.normalized()).norm(),
            1e-9);
}

}  // namespace
}  // namespace calstand::sim
