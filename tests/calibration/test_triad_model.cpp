// TriadModel against a hand-built matrix: y = (I + M)x + B written out component by component,
// and the scalar parameters (bias, scale errors, symmetric pairs) read off by hand.
#include <gtest/gtest.h>

#include <random>

#include "calibration/triad_model.hpp"

using calstand::calibration::TriadModel;
using calstand::calibration::Vector9d;

namespace {

// Rows x, y, z: [[e_x, δ_xy, δ_xz], [δ_yx, e_y, δ_yz], [δ_zx, δ_zy, e_z]], all distinct.
TriadModel hand_built() {
  TriadModel t;
  t.M << 0.010, 0.002, -0.001,  //
      0.003, -0.020, 0.0005,    //
      -0.004, 0.0007, 0.015;
  t.B << 0.05, -0.03, 0.02;
  return t;
}

}  // namespace

TEST(TriadModel, MeasureIsIdentityPlusMTimesXPlusBias) {
  const TriadModel t = hand_built();
  const double x = 1.5, y = -2.0, z = 9.81;
  const Eigen::Vector3d m = t.measure({x, y, z});
  // Written out: each output is its own axis scaled by 1 + e_j plus the other axes' δ_jk.
  EXPECT_NEAR(m.x(), (1 + 0.010) * x + 0.002 * y - 0.001 * z + 0.05, 1e-14);
  EXPECT_NEAR(m.y(), 0.003 * x + (1 - 0.020) * y + 0.0005 * z - 0.03, 1e-14);
  EXPECT_NEAR(m.z(), -0.004 * x + 0.0007 * y + (1 + 0.015) * z + 0.02, 1e-14);
}

TEST(TriadModel, CompensateUndoesMeasure) {
  const TriadModel t = hand_built();
  std::mt19937_64 rng(16);
  std::uniform_real_distribution<double> u(-20.0, 20.0);
  for (int i = 0; i < 100; ++i) {
    const Eigen::Vector3d x(u(rng), u(rng), u(rng));
    // ‖(I + M)⁻¹‖ ≈ 1 and |y| ≤ 35: a few ulps of 35 after one LU solve.
    EXPECT_LT((t.compensate(t.measure(x)) - x).norm(), 1e-12) << i;
  }
  // And the other way round: compensate gives the x whose measurement is y.
  const Eigen::Vector3d y(3.0, -1.0, 9.7);
  EXPECT_LT((t.measure(t.compensate(y)) - y).norm(), 1e-12);
}

TEST(TriadModel, ScalarParametersAreBiasDiagonalAndPairSums) {
  const Vector9d theta = hand_built().scalar_parameters();
  const double expected[9] = {0.05,  -0.03,  0.02,              // bias x y z
                              0.010, -0.020, 0.015,             // scale_error x y z
                              0.005, -0.005, 0.0005 + 0.0007};  // xy, xz, yz pairs
  for (int k = 0; k < 9; ++k) EXPECT_NEAR(theta[k], expected[k], 1e-15) << k;
}

TEST(TriadModel, FromScalarParametersSplitsPairsEvenly) {
  Vector9d theta;
  theta << 0.1, 0.2, 0.3, 1e-3, 2e-3, 3e-3, 4e-4, -6e-4, 8e-4;
  const TriadModel t = TriadModel::from_scalar_parameters(theta);
  Eigen::Matrix3d expected_M;
  expected_M << 1e-3, 2e-4, -3e-4,  //
      2e-4, 2e-3, 4e-4,             //
      -3e-4, 4e-4, 3e-3;
  EXPECT_LT((t.M - expected_M).norm(), 1e-18);
  EXPECT_EQ(t.B, Eigen::Vector3d(0.1, 0.2, 0.3));
  // The round trip through the scalar parameters is exact for a symmetric M …
  EXPECT_LT((t.scalar_parameters() - theta).norm(), 1e-18);
  // … and keeps the pairs (not the split) of an asymmetric one.
  const TriadModel a = hand_built();
  const TriadModel s = TriadModel::from_scalar_parameters(a.scalar_parameters());
  EXPECT_LT((s.M - 0.5 * (a.M + a.M.transpose())).norm(), 1e-17);
}
