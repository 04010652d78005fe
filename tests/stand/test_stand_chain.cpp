// Stand kinematics (SPEC §5): hand-computed cases and an independent computation of
// A = A_mount · A_n(θ_n) · … · A_1(θ_1) · A_base.
#include <gtest/gtest.h>

#include <cmath>

#include "calibration/stand_chain.hpp"

using calstand::calibration::StandChain;
using Eigen::Matrix3d;
using Eigen::Vector3d;

namespace {
constexpr double kTight = 1e-14;  // a few ulps of O(1) products of rotation matrices
}

TEST(StandChain, SingleVerticalAxisTurnsEastIntoMinusY) {
  // A turntable at +90°: the body x axis now points North, body y West; East (ENU x) is
  // seen along −y, North along +x; Up stays Up.
  const StandChain chain({{"yaw", Vector3d::UnitZ()}}, Vector3d::Zero(), Vector3d::Zero());
  const Matrix3d A = chain.dcm({90.0});
  EXPECT_TRUE((A * Vector3d(1, 0, 0)).isApprox(Vector3d(0, -1, 0), kTight));
  EXPECT_TRUE((A * Vector3d(0, 1, 0)).isApprox(Vector3d(1, 0, 0), kTight));
  EXPECT_TRUE((A * Vector3d(0, 0, 1)).isApprox(Vector3d(0, 0, 1), kTight));
  // A positive turn spins the body about +z.
  EXPECT_TRUE(chain.spin_axis_body({90.0}, 0).isApprox(Vector3d::UnitZ(), kTight));
}
