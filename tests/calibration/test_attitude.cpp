// The paper's attitude formulas against independent constructions (docs/calibration.md).
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>

#include "calibration/attitude.hpp"
#include "calibration/reference.hpp"

using namespace calstand::calibration;

namespace {

Eigen::Matrix3d Rx(double t) { return rotation_about(Eigen::Vector3d::UnitX(), t); }
Eigen::Matrix3d Ry(double t) { return rotation_about(Eigen::Vector3d::UnitY(), t); }
Eigen::Matrix3d Rz(double t) { return rotation_about(Eigen::Vector3d::UnitZ(), t); }

}  // namespace

TEST(Attitude, EulerKrylovMatchesRotationProduct) {
  std::mt19937_64 rng(20261212);
  std::uniform_real_distribution<double> u(-3.1, 3.1);
  for (int i = 0; i < 200; ++i) {
    const double al = u(rng), be = u(rng), ga = u(rng);
    const Eigen::Matrix3d A = dcm_from_quaternion(quaternion_from_euler_krylov(al, be, ga));
    const Eigen::Matrix3d expected = (Ry(ga) * Rx(be) * Rz(al)).transpose();
    EXPECT_LT((A - expected).cwiseAbs().maxCoeff(), 1e-14);
    EXPECT_LT((A * A.transpose() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), 1e-14);
    EXPECT_NEAR(A.determinant(), 1.0, 1e-14);
  }
}

TEST(Attitude, HandComputedCases) {
  // α = 90° about Up: A = Rz(90°)ᵀ, so East reads as body (0, −1, 0).
  const Eigen::Matrix3d A = dcm_from_quaternion(quaternion_from_euler_krylov(kDegToRad * 90, 0, 0));
  EXPECT_LT((A * Eigen::Vector3d::UnitX() - Eigen::Vector3d(0, -1, 0)).norm(), 1e-15);
  // β = 90° about East: A = Rx(90°)ᵀ, so Up reads as body (0, 1, 0).
  const Eigen::Matrix3d B = dcm_from_quaternion(quaternion_from_euler_krylov(0, kDegToRad * 90, 0));
  EXPECT_LT((B * Eigen::Vector3d::UnitZ() - Eigen::Vector3d(0, 1, 0)).norm(), 1e-15);
  // Identity.
  EXPECT_LT((dcm_from_quaternion({}) - Eigen::Matrix3d::Identity()).norm(), 1e-16);
}

TEST(Attitude, QuaternionFromDcmRoundTrip) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int i = 0; i < 500; ++i) {
    Quaternion q{n(rng), n(rng), n(rng), n(rng)};
    q = normalized(q);
    if (q.a < 0) q = {-q.a, -q.b, -q.c, -q.d};
    const Quaternion r = quaternion_from_dcm(dcm_from_quaternion(q));
    EXPECT_NEAR(r.a, q.a, 1e-14);
    EXPECT_NEAR(r.b, q.b, 1e-14);
    EXPECT_NEAR(r.c, q.c, 1e-14);
    EXPECT_NEAR(r.d, q.d, 1e-14);
  }
}

TEST(Reference, NormalGravityWgs84) {
  // Published WGS-84 normal gravity on the ellipsoid: equator 9.7803253359, pole 9.8321849378.
  EXPECT_NEAR(normal_gravity_mps2(0.0, 0.0), 9.7803253359, 1e-9);
  EXPECT_NEAR(normal_gravity_mps2(90.0, 0.0), 9.8321849378, 1e-9);
  // Free-air gradient near the surface is about −3.086e-6 s⁻² per metre.
  const double dg = normal_gravity_mps2(45.0, 1000.0) - normal_gravity_mps2(45.0, 0.0);
  EXPECT_NEAR(dg, -3.086e-3, 0.01e-3);
}

TEST(Reference, RateStepAddsEarthComponentAlongSpin) {
  const double lat = 50.45;
  // Body = ENU, spin about Up at 1 rad/s: mean rate = (1 + Ω sin φ) about z.
  const Eigen::Vector3d w =
      rate_step_reference_body_radps(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0, 0, 1.0), lat);
  EXPECT_NEAR(w.z(), 1.0 + kEarthRate_radps * std::sin(lat * kDegToRad), 1e-15);
  EXPECT_EQ(w.x(), 0.0);
  EXPECT_EQ(w.y(), 0.0);
}
