// Stand kinematics (docs/configuration.md): hand-computed cases, an independent computation of
// A = A_mount · A_n(θ_n) · … · A_1(θ_1) · A_base, round trips, the spin axis against a finite
// difference of A, and `standcal attitude` against the same independent computation.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>

#include "calibration/stand_chain.hpp"
#include "config/load_config.hpp"
#include "config/make_stand_chain.hpp"

using calstand::calibration::StandChain;
using Eigen::Matrix3d;
using Eigen::Vector3d;

namespace {

constexpr double kTight = 1e-14;  // a few ulps of O(1) products of rotation matrices
constexpr double kDeg = M_PI / 180.0;

// Independent of calstand's code: Eigen's AngleAxis, and the base/mount DCM from the
// docs/calibration.md check A = (R_y(γ)·R_x(β)·R_z(α))ᵀ rather than the paper's half-angle
// quaternion. The chain is written in the other order: body → ENU as rotations about axes expressed
// in ENU, C = R(n1_E, θ1) · R(n2_E, θ2) · … · A_baseᵀ · A_mountᵀ, with n1_E = A_baseᵀ·n1 and n2_E =
// R(n1_E, θ1)·A_baseᵀ·n2 (the inner axis carried by the outer carriage); A = Cᵀ.
Matrix3d ek_dcm(const Vector3d& ek_deg) {
  const Matrix3d Rz = Eigen::AngleAxisd(ek_deg.x() * kDeg, Vector3d::UnitZ()).toRotationMatrix();
  const Matrix3d Rx = Eigen::AngleAxisd(ek_deg.y() * kDeg, Vector3d::UnitX()).toRotationMatrix();
  const Matrix3d Ry = Eigen::AngleAxisd(ek_deg.z() * kDeg, Vector3d::UnitY()).toRotationMatrix();
  return (Ry * Rx * Rz).transpose();
}

Matrix3d independent_dcm(const std::vector<Vector3d>& axes, const std::vector<double>& deg,
                         const Vector3d& base_ek, const Vector3d& mount_ek) {
  const Matrix3d Bt = ek_dcm(base_ek).transpose();  // base → ENU
  Matrix3d carried = Bt;                            // carriage k-1 → ENU
  Matrix3d C = Matrix3d::Identity();
  for (size_t k = 0; k < axes.size(); ++k) {
    const Vector3d n_enu = (carried * axes[k].normalized()).normalized();
    const Matrix3d R = Eigen::AngleAxisd(deg[k] * kDeg, n_enu).toRotationMatrix();
    C = R * C;
    carried = R * carried;
  }
  return (C * Bt * ek_dcm(mount_ek).transpose()).transpose();
}

}  // namespace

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

TEST(StandChain, HorizontalInnerAxisPutsBodyYUp) {
  // Outer vertical at 0, inner along East at +90°: the carriage turned +90° about East takes
  // body y to Up, so Up is seen along +y and North along −z.
  const StandChain chain({{"outer", Vector3d::UnitZ()}, {"inner", Vector3d::UnitX()}},
                         Vector3d::Zero(), Vector3d::Zero());
  const Matrix3d A = chain.dcm({0.0, 90.0});
  EXPECT_TRUE((A * Vector3d(0, 0, 1)).isApprox(Vector3d(0, 1, 0), kTight));
  EXPECT_TRUE((A * Vector3d(0, 1, 0)).isApprox(Vector3d(0, 0, -1), kTight));
  // Spinning the outer (vertical) axis is seen in the body along Up, i.e. +y.
  EXPECT_TRUE(chain.spin_axis_body({0.0, 90.0}, 0).isApprox(Vector3d(0, 1, 0), kTight));
  EXPECT_TRUE(chain.spin_axis_body({0.0, 90.0}, 1).isApprox(Vector3d(1, 0, 0), kTight));
}

TEST(StandChain, TiltedInnerAxisHalfTurn) {
  // Inner axis n = (1, 0, 1)/√2 tilted 45°; a half turn about it is the reflection-like
  // R = 2nnᵀ − I = [[0,0,1],[0,−1,0],[1,0,0]]. With the outer axis at +90° first, East goes
  // to (0, −1, 0) on the outer carriage, then to R·(0, −1, 0) = (0, 1, 0).
  const StandChain chain({{"outer", Vector3d::UnitZ()}, {"inner", Vector3d(1, 0, 1)}},
                         Vector3d::Zero(), Vector3d::Zero());
  const Matrix3d A = chain.dcm({90.0, 180.0});
  EXPECT_TRUE((A * Vector3d(1, 0, 0)).isApprox(Vector3d(0, 1, 0), kTight));
  // Up: stays Up on the outer carriage, then R·(0, 0, 1) = (1, 0, 0).
  EXPECT_TRUE((A * Vector3d(0, 0, 1)).isApprox(Vector3d(1, 0, 0), kTight));
  EXPECT_TRUE(chain.axis_vector(1).isApprox(Vector3d(1, 0, 1) / std::sqrt(2.0), kTight));
}

TEST(StandChain, BaseAndMountAngles) {
  // Base α = 90° (about Up): A_base = R_z(90°)ᵀ. Mount β = 90° (about x): A_mount = R_x(90°)ᵀ.
  // East → base (0, −1, 0) → mount R_x(−90°)·(0, −1, 0) = (0, 0, 1): East along body +z.
  const StandChain chain({{"yaw", Vector3d::UnitZ()}}, Vector3d(90, 0, 0), Vector3d(0, 90, 0));
  const Matrix3d A = chain.dcm({0.0});
  EXPECT_TRUE((A * Vector3d(1, 0, 0)).isApprox(Vector3d(0, 0, 1), kTight));
  // The yaw axis (Up in the base frame) is seen through the mount along R_x(−90°)·z = (0, 1, 0).
  EXPECT_TRUE(chain.spin_axis_body({0.0}, 0).isApprox(Vector3d(0, 1, 0), kTight));
}

TEST(StandChain, AgreesWithIndependentChainTo1e12) {
  // Seeded random stands: 1–3 axes of random direction, random base, mount and angles.
  std::mt19937_64 rng(20240531);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    const int n = 1 + trial % 3;
    std::vector<calstand::calibration::StandAxisGeometry> geo;
    std::vector<Vector3d> axes;
    std::vector<double> deg;
    for (int k = 0; k < n; ++k) {
      Vector3d a(u(rng), u(rng), u(rng));
      axes.push_back(a);
      geo.push_back({"a" + std::to_string(k), a});
      deg.push_back(180.0 * u(rng));
    }
    const Vector3d base(180 * u(rng), 90 * u(rng), 180 * u(rng));
    const Vector3d mount(180 * u(rng), 90 * u(rng), 180 * u(rng));
    const StandChain chain(geo, base, mount);
    const Matrix3d A = chain.dcm(deg);
    const Matrix3d B = independent_dcm(axes, deg, base, mount);
    EXPECT_LT((A - B).cwiseAbs().maxCoeff(), 1e-12) << "trial " << trial;
    // Orthonormal, proper, and the quaternion gives A back.
    EXPECT_LT((A * A.transpose() - Matrix3d::Identity()).cwiseAbs().maxCoeff(), 1e-14);
    EXPECT_NEAR(A.determinant(), 1.0, 1e-14);
    const Matrix3d Aq = calstand::calibration::dcm_from_quaternion(chain.attitude(deg));
    EXPECT_LT((A - Aq).cwiseAbs().maxCoeff(), 1e-14);
  }
}

TEST(StandChain, SpinAxisMatchesTheDerivativeOfA) {
  // v_body = A·v_enu; turning axis i at rate θ̇ gives dA/dt = −[ω×]·A with ω = θ̇·s_i in body
  // axes. Central difference with h = 1e-4°: truncation O(h²) ≈ 1e-12 relative, rounding
  // ≈ 1e-16 / 1.7e-6 ≈ 1e-10; 1e-8 leaves margin for both.
  const StandChain chain({{"outer", Vector3d(1, 0, 0)},
                          {"mid", Vector3d(0.2, 1, 0.3)},
                          {"inner", Vector3d(0.3, -0.1, 1)}},
                         Vector3d(10, 5, -3), Vector3d(-20, 30, 40));
  const std::vector<double> deg = {33.0, -71.0, 125.0};
  const double h = 1e-4;
  for (int i = 0; i < 3; ++i) {
    auto plus = deg, minus = deg;
    plus[i] += h;
    minus[i] -= h;
    const Matrix3d dA = (chain.dcm(plus) - chain.dcm(minus)) / (2 * h * kDeg);
    const Matrix3d W = -dA * chain.dcm(deg).transpose();  // = [ω×] for unit rate
    const Vector3d omega(W(2, 1), W(0, 2), W(1, 0));
    EXPECT_LT((omega - chain.spin_axis_body(deg, i)).norm(), 1e-8) << "axis " << i;
  }
}

TEST(StandChain, RejectsBadChains) {
  EXPECT_THROW(StandChain({}, Vector3d::Zero(), Vector3d::Zero()), std::invalid_argument);
  EXPECT_THROW(StandChain({{"a", Vector3d::Zero()}}, Vector3d::Zero(), Vector3d::Zero()),
               std::invalid_argument);
  EXPECT_THROW(StandChain({{"a", Vector3d::UnitZ()}, {"a", Vector3d::UnitX()}}, Vector3d::Zero(),
                          Vector3d::Zero()),
               std::invalid_argument);
  const StandChain ok({{"a", Vector3d::UnitZ()}}, Vector3d::Zero(), Vector3d::Zero());
  EXPECT_THROW(ok.dcm({1.0, 2.0}), std::invalid_argument);
  EXPECT_THROW(ok.spin_axis_body({1.0}, 1), std::invalid_argument);
}

namespace {

// Runs a shell command; its stdout in `out`, the exit status returned (-1 if it did not exit).
int run_capture(const std::string& cmd, std::string& out) {
  FILE* p = popen(cmd.c_str(), "r");
  if (p == nullptr) return -1;
  out.clear();
  char buf[4096];
  for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, p)) > 0;) out.append(buf, n);
  const int rc = pclose(p);
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

}  // namespace

TEST(StandcalAttitude, AgreesWithIndependentChainForTiltedAxisBaseAndMount) {
  // The acceptance case of the kinematics: a two-axis stand with a tilted inner axis and non-zero
  // base and mount.
  std::ifstream in(std::string(CALSTAND_SOURCE_DIR) + "/config/standd.example.toml");
  std::stringstream text;
  text << in.rdbuf();
  std::string cfg = text.str();
  auto replace = [&](const std::string& from, const std::string& to) {
    const auto pos = cfg.find(from);
    ASSERT_NE(pos, std::string::npos) << from;
    cfg.replace(pos, from.size(), to);
  };
  replace("base = {alpha_deg = 0.0, beta_deg = 0.0, gamma_deg = 0.0}",
          "base = {alpha_deg = 12.5, beta_deg = -1.25, gamma_deg = 0.75}");
  replace("mount = {alpha_deg = 0.0, beta_deg = 0.0, gamma_deg = 0.0}",
          "mount = {alpha_deg = -33.0, beta_deg = 4.0, gamma_deg = 91.0}");
  const std::string path = std::string(CALSTAND_BINARY_DIR) + "/tests/stand/attitude_test.toml";
  std::ofstream(path) << cfg;

  const std::string cmd = std::string(CALSTAND_BINARY_DIR) + "/tools/standcal attitude --config " +
                          path + " inner=-47.25 outer=123.5";
  std::string out;
  ASSERT_EQ(run_capture(cmd, out), 0) << out;
  const auto stand = calstand::config::load_stand_config(path);
  const Matrix3d B =
      independent_dcm({stand.table.axes[0].axis, stand.table.axes[1].axis}, {123.5, -47.25},
                      Vector3d(12.5, -1.25, 0.75), Vector3d(-33.0, 4.0, 91.0));

  // The labelled text: the angles in the chain's order with their unit, each quaternion
  // component by name, A's rows by body axis under East/North/Up.
  EXPECT_NE(out.find("stand angles (deg): outer = 123.5, inner = -47.25\n"), std::string::npos)
      << out;
  EXPECT_NE(out.find("quaternion (ENU to body"), std::string::npos) << out;
  EXPECT_NE(out.find("direction cosine matrix A (ENU to body"), std::string::npos) << out;
  auto after = [&](const std::string& label) {
    const auto at = out.find(label);
    EXPECT_NE(at, std::string::npos) << label << " in\n" << out;
    return at == std::string::npos ? std::string() : out.substr(at + label.size());
  };
  const calstand::calibration::Quaternion q{std::stod(after("qw = ")), std::stod(after("qx = ")),
                                            std::stod(after("qy = ")), std::stod(after("qz = "))};
  EXPECT_NE(out.find("East"), std::string::npos);
  for (int r = 0; r < 3; ++r) {
    std::istringstream row(after(std::string(1, static_cast<char>('x' + r)) + "_body "));
    for (int c = 0; c < 3; ++c) {
      double v = NAN;
      row >> v;
      EXPECT_NEAR(v, B(r, c), 1e-12) << r << c;
    }
  }
  // The paper's (a, b, c, d) of the same A, a ≥ 0.
  EXPECT_GE(q.a, 0.0);
  EXPECT_LT((calstand::calibration::dcm_from_quaternion(q) - B).cwiseAbs().maxCoeff(), 1e-12);

  // --json: the same numbers, by name.
  std::string json_text;
  ASSERT_EQ(run_capture(cmd + " --json", json_text), 0) << json_text;
  const nlohmann::json j = nlohmann::json::parse(json_text);
  EXPECT_EQ(j["angles_deg"]["outer"].get<double>(), 123.5);
  EXPECT_EQ(j["angles_deg"]["inner"].get<double>(), -47.25);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c)
      EXPECT_NEAR(j["dcm_enu_to_body"][r][c].get<double>(), B(r, c), 1e-12) << r << c;
  const calstand::calibration::Quaternion qj{
      j["quaternion"]["qw"].get<double>(), j["quaternion"]["qx"].get<double>(),
      j["quaternion"]["qy"].get<double>(), j["quaternion"]["qz"].get<double>()};
  EXPECT_GE(qj.a, 0.0);
  EXPECT_LT((calstand::calibration::dcm_from_quaternion(qj) - B).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_TRUE(j["convention"].is_string());
}
