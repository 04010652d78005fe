// Observability of the 9 scalar parameters: rank, naming of what is left out, covariance.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <random>

#include "calibration/observability.hpp"
#include "calibration/scalar_regressors.hpp"

using namespace calstand::calibration;

namespace {

Eigen::Vector3d random_unit(std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  return Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized();
}

}  // namespace

TEST(ScalarRegressors, RowIsFirstOrderExpansionOfTheNorm) {
  // With y = (I + M)x + B and tiny M, B, ½(|y|²/|x|² − 1) equals the row times θ to second
  // order: check with M, B of 1e-6 so that the second-order remainder is ~1e-12.
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1e-6, 1e-6);
  Eigen::Matrix3d M;
  for (int i = 0; i < 9; ++i) M(i / 3, i % 3) = u(rng);
  const Eigen::Vector3d B(u(rng), u(rng), u(rng));
  const double g = 9.8;
  Vector9d theta;
  theta << B / g, M(0, 0), M(1, 1), M(2, 2), M(0, 1) + M(1, 0), M(0, 2) + M(2, 0),
      M(1, 2) + M(2, 1);
  for (int k = 0; k < 50; ++k) {
    const Eigen::Vector3d xb = random_unit(rng);
    const Eigen::Vector3d y = (Eigen::Matrix3d::Identity() + M) * (g * xb) + B;
    EXPECT_NEAR(scalar_observation(y, g), scalar_regressor_row(xb) * theta, 1e-11);
  }
}

TEST(Observability, RandomAttitudesFullRank) {
  std::mt19937_64 rng(5);
  Eigen::MatrixXd J(24, 9);
  for (int i = 0; i < 24; ++i) J.row(i) = scalar_regressor_row(random_unit(rng));
  const auto rep = analyse_observability(J);
  EXPECT_EQ(rep.rank, 9);
  EXPECT_TRUE(rep.unobservable.empty());
  EXPECT_TRUE(std::all_of(rep.estimable.begin(), rep.estimable.end(), [](bool b) { return b; }));
  // covariance_unit must be (JᵀJ)⁻¹ when full rank.
  const Matrix9d expected = (J.transpose() * J).inverse();
  EXPECT_LT((rep.covariance_unit - expected).norm() / expected.norm(), 1e-10);
  // The condition number is σ_max/σ_min of J.
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(J);
  EXPECT_NEAR(rep.condition_number, svd.singularValues()(0) / svd.singularValues()(8), 1e-9);
}

TEST(Observability, SixPositionsLeaveThePairsOut) {
  Eigen::MatrixXd J(6, 9);
  for (int k = 0; k < 3; ++k) {
    J.row(2 * k) = scalar_regressor_row(Eigen::Vector3d::Unit(k));
    J.row(2 * k + 1) = scalar_regressor_row(-Eigen::Vector3d::Unit(k));
  }
  const auto rep = analyse_observability(J);
  EXPECT_EQ(rep.rank, 6);
  ASSERT_EQ(rep.unobservable.size(), 3u);
  EXPECT_THAT(rep.unobservable, ::testing::Contains("nonorthogonality.xy"));
  EXPECT_THAT(rep.unobservable, ::testing::Contains("nonorthogonality.xz"));
  EXPECT_THAT(rep.unobservable, ::testing::Contains("nonorthogonality.yz"));
  for (int i = 0; i < 6; ++i) EXPECT_TRUE(rep.estimable[i]) << kParameterNames[i];
  for (int i = 6; i < 9; ++i) EXPECT_FALSE(rep.estimable[i]) << kParameterNames[i];
  // For ±unit-axis rows: bias_k from the difference (σ² = 1/2), e_k from the sum (1/2).
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(rep.covariance_unit(i, i), 0.5, 1e-12);
  EXPECT_EQ(rep.covariance_unit(6, 6), 0.0);
}

TEST(Observability, MixedNullSpaceNamesTheCombination) {
  // Make the x̄ȳ column a copy of the x̄² column: only their sum is determined.
  std::mt19937_64 rng(9);
  Eigen::MatrixXd J(20, 9);
  for (int i = 0; i < 20; ++i) J.row(i) = scalar_regressor_row(random_unit(rng));
  J.col(6) = J.col(3);  // nonorthogonality.xy indistinguishable from scale_error.x
  const auto rep = analyse_observability(J);
  EXPECT_EQ(rep.rank, 8);
  ASSERT_EQ(rep.unobservable.size(), 1u);
  EXPECT_EQ(rep.unobservable[0], "scale_error.x - nonorthogonality.xy");
  EXPECT_FALSE(rep.estimable[3]);
  EXPECT_FALSE(rep.estimable[6]);
  EXPECT_TRUE(rep.estimable[0]);
}

TEST(Observability, NearlySingularCountsAsUnobservable) {
  // 6 positions a few arcseconds off: the pair columns are ~1e-5, below the threshold.
  Eigen::MatrixXd J(6, 9);
  std::mt19937_64 rng(3);
  std::normal_distribution<double> n(0.0, 5e-5);
  for (int k = 0; k < 3; ++k)
    for (int s = 0; s < 2; ++s) {
      Eigen::Vector3d x = (s ? -1.0 : 1.0) * Eigen::Vector3d::Unit(k);
      x += Eigen::Vector3d(n(rng), n(rng), n(rng));
      J.row(2 * k + s) = scalar_regressor_row(x.normalized());
    }
  const auto rep = analyse_observability(J);
  EXPECT_EQ(rep.rank, 6);
  EXPECT_EQ(rep.unobservable.size(), 3u);
}

TEST(Observability, CombinationNameFormatting) {
  Vector9d v = Vector9d::Zero();
  v(1) = -0.5;
  v(4) = 1.0;
  v(8) = 0.01;  // below 5 %: dropped
  EXPECT_EQ(combination_name(v), "0.5*bias.y - scale_error.y");
  EXPECT_EQ(combination_name(-v), "0.5*bias.y - scale_error.y");
  EXPECT_EQ(combination_name(2 * v), "0.5*bias.y - scale_error.y");
}

TEST(Observability, RejectsWrongShape) {
  EXPECT_THROW(analyse_observability(Eigen::MatrixXd::Zero(4, 8)), std::invalid_argument);
}
