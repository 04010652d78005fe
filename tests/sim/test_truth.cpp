// --print-truth's numbers: the first-order (linear) forms and the exact P-based ones
// (P = ((I+M)(I+M)ᵀ)^½), checked against constructions with known answers.

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "calibration/attitude.hpp"
#include "config/load_config.hpp"
#include "sim_stand/truth.hpp"

namespace calstand::sim {
namespace {

TEST(Truth, SymmetricMisalignmentExactEqualsFirstOrder) {
  // I + M symmetric positive definite → P = I + M: both forms agree exactly.
  TriadTruth t;
  t.M << 0.01, 0.002, -0.001, 0.002, -0.02, 0.0005, -0.001, 0.0005, 0.015;
  const nlohmann::json j = triad_truth_json(t);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(j["exact"]["scale_error"][i].get<double>(), j["scale_error"][i].get<double>(),
                1e-14);
  }
  EXPECT_NEAR(j["exact"]["nonorthogonality"]["xy"].get<double>(), 0.004, 1e-14);
  EXPECT_NEAR(j["nonorthogonality"]["xy"].get<double>(), 0.004, 1e-15);
  EXPECT_NEAR(j["nonorthogonality"]["yz"].get<double>(), 0.001, 1e-15);
}

TEST(Truth, PureRotationHasNoScaleOrPairs) {
  // I + M = R, a rotation by θ about n: the scalar method sees |Rx| = |x|, nothing to
  // calibrate, so the exact forms are 0. The first-order forms are not: the symmetric part of
  // R − I is (1 − cos θ)(n nᵀ − I), second order in θ — the difference between the two.
  TriadTruth t;
  const Eigen::Vector3d n = Eigen::Vector3d(1, 2, 3).normalized();
  const double theta = 0.05;
  t.M = calibration::rotation_about(n, theta) - Eigen::Matrix3d::Identity();
  const nlohmann::json j = triad_truth_json(t);
  const double k = 1 - std::cos(theta);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(j["exact"]["scale_error"][i].get<double>(), 0, 1e-14);
    EXPECT_NEAR(j["scale_error"][i].get<double>(), k * (n[i] * n[i] - 1), 1e-14);
  }
  const int pair[3][2] = {{0, 1}, {0, 2}, {1, 2}};
  const char* names[3] = {"xy", "xz", "yz"};
  for (int p = 0; p < 3; ++p) {
    EXPECT_NEAR(j["exact"]["nonorthogonality"][names[p]].get<double>(), 0, 1e-14);
    EXPECT_NEAR(j["nonorthogonality"][names[p]].get<double>(),
                2 * k * n[pair[p][0]] * n[pair[p][1]], 1e-14);
  }
}

TEST(Truth, CompensationRestoresTheNorm) {
  const std::string path = std::string(CALSTAND_SOURCE_DIR) + "/config/sim.toml";
  const config::StandConfig stand = config::load_stand_config(path);
  const SimConfig sim = load_sim_config(path);
  const nlohmann::json j = truth_json(stand, sim);
  Eigen::Matrix3d C;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c)
      C(r, c) = j["accelerometer"]["exact"]["compensation"]["matrix"][r][c].get<double>();
  const TriadTruth& t = sim.accelerometer;
  std::mt19937_64 rng(1);
  std::normal_distribution<double> n;
  for (int k = 0; k < 20; ++k) {
    const Eigen::Vector3d x(n(rng), n(rng), n(rng));
    const Eigen::Vector3d y = (Eigen::Matrix3d::Identity() + t.M) * x + t.B;
    EXPECT_NEAR((C * (y - t.B)).norm(), x.norm(), 1e-12);
  }
  EXPECT_EQ(j["seed"].get<uint64_t>(), sim.seed);
  EXPECT_DOUBLE_EQ(j["table"]["axes"]["outer"]["bias_arcsec"].get<double>(), 45.0);
  EXPECT_EQ(j["accelerometer"]["misalignment"][0][1].get<double>(), t.M(0, 1));
}

}  // namespace
}  // namespace calstand::sim
