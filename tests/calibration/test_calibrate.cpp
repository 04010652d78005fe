// Recovery of a known truth by calibrate(): noise-free exactness, noisy consistency with the
// Cramér–Rao bound and with a Monte-Carlo spread, rank deficiency, outliers, attitude source.
// The data come from sim_truth.hpp (docs/calibration.md; forward model, independent of the
// estimators).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <random>

#include "bounds.hpp"
#include "calibration/calibrate.hpp"
#include "calibration/scalar_regressors.hpp"
#include "sim_truth.hpp"

using namespace calstand::calibration;
using namespace calstand::calibration::test;

namespace {

SolveOptions options(Method m, AttitudeSource a = AttitudeSource::encoder) {
  SolveOptions o;
  o.method = m;
  o.angles = a;
  o.site.latitude_deg = kLat;
  o.latitude_known = true;
  return o;
}

// Estimate minus truth, biases divided by the reference magnitude (g or Ω).
Vector9d normalised_error(const TriadEstimate& t, const Vector9d& truth, double ref) {
  Vector9d d = t.theta - truth;
  d.head<3>() /= ref;
  return d;
}

// The Cramér–Rao bound of what the scalar method sees (bounds.hpp).
Matrix9d scalar_crb(const TriadTruth& truth, const std::vector<Eigen::Vector3d>& x,
                    const std::vector<Eigen::Matrix3d>& cov) {
  return attitude_free_crb(truth, x, cov);
}

}  // namespace

// Acceptance: noise-free, parameters 1e-4–1e-3, 24 random attitudes, both triads, gyro at
// Earth rate only. The linear estimate is of the paper's quantities (e_j = M_jj,
// p_jk = δ_jk + δ_kj) to second order: after its second-order pass what remains is
// O(|W|·|M|) ≤ ~1e-6 (W the antisymmetric part of M): within 2e-6. The nonlinear and
// vector ones are exact: within 1e-9 (in practice ~1e-14). Five seeds.
TEST(Calibrate, NoiseFreeTwentyFourAttitudes) {
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    std::mt19937_64 rng(seed);
    const TriadTruth acc = random_truth(rng, 1e-4 * 9.81, 1e-3 * 9.81, 1e-4, 1e-3, 1e-4, 1e-3);
    const TriadTruth gyro =
        random_truth(rng, 1e-4 * kEarthRate_radps, 1e-3 * kEarthRate_radps, 1e-4, 1e-3, 1e-4, 1e-3);
    const double g = normal_gravity_mps2(kLat, 0.0);
    Positions pos;
    for (int i = 0; i < 24; ++i)
      pos.push_back(static_position(rng, i, random_attitude(rng), acc, gyro, g, kLat, {}));

    const CalibrationResult lin = calibrate(pos, options(Method::linear));
    const CalibrationResult nl = calibrate(pos, options(Method::nonlinear));
    const CalibrationResult vec = calibrate(pos, options(Method::vector));
    for (const auto& [truth, ref, name] :
         {std::tuple{acc, g, "acc"}, std::tuple{gyro, kEarthRate_radps, "gyro"}}) {
      const bool is_acc = std::string(name) == "acc";
      const TriadEstimate& l = is_acc ? lin.accelerometer : lin.gyroscope;
      const TriadEstimate& n = is_acc ? nl.accelerometer : nl.gyroscope;
      const TriadEstimate& v = is_acc ? vec.accelerometer : vec.gyroscope;
      ASSERT_TRUE(l.identifiable && n.identifiable && v.identifiable) << name << " " << n.reason;
      EXPECT_EQ(l.rank, 9);
      EXPECT_EQ(n.rank, 9);
      EXPECT_EQ(v.rank, 12);
      EXPECT_TRUE(n.sigma_from_residuals);
      const Vector9d theta = truth.theta();
      EXPECT_LT(normalised_error(l, truth.theta_first_order(), ref).cwiseAbs().maxCoeff(), 2e-6)
          << name << " seed " << seed;
      EXPECT_LT(normalised_error(n, theta, ref).cwiseAbs().maxCoeff(), 1e-9)
          << name << " seed " << seed;
      EXPECT_LT(normalised_error(v, theta, ref).cwiseAbs().maxCoeff(), 1e-9)
          << name << " seed " << seed;
      ASSERT_TRUE(v.misalignment.has_value());
      EXPECT_LT((*v.misalignment - truth.M).cwiseAbs().maxCoeff(), 1e-9) << name;
      // Compensation recovers the reference's length: |P⁻¹(y − B)| = |x|.
      const Eigen::Vector3d y = is_acc ? pos[3].acc_mean_mps2 : pos[3].gyro_mean_radps;
      EXPECT_NEAR((n.compensation_matrix * (y - n.compensation_bias)).norm() / ref, 1.0, 1e-12);
      EXPECT_TRUE(n.outlier_rows.empty()) << name;
    }
  }
}

// With a symmetric M (no rotation part) the scalar quantities are exactly e_j = M_jj,
// p_jk = 2 M_jk, and the linear fit's remaining error is third order (~|M|³ ≈ 1e-8).
TEST(Calibrate, NoiseFreeSymmetricLinearIsThirdOrder) {
  for (std::uint64_t seed = 11; seed <= 15; ++seed) {
    std::mt19937_64 rng(seed);
    TriadTruth acc = random_truth(rng, 1e-4 * 9.81, 1e-3 * 9.81, 1e-4, 1e-3, 1e-4, 1e-3);
    acc.M = (0.5 * (acc.M + acc.M.transpose())).eval();
    const double g = normal_gravity_mps2(kLat, 0.0);
    Positions pos;
    for (int i = 0; i < 24; ++i)
      pos.push_back(static_position(rng, i, random_attitude(rng), acc, acc, g, kLat, {}));
    const TriadEstimate l = calibrate(pos, options(Method::linear)).accelerometer;
    EXPECT_LT(normalised_error(l, acc.theta(), g).cwiseAbs().maxCoeff(), 1e-7) << seed;
  }
}

namespace {

// MEMS grade (issue 2 acceptance): biases 0.05–0.12 m/s² and 0.01–0.02 rad/s, scale errors
// 1–2 %, δ of 1e-3–5e-3; 24 static attitudes; gyroscope on 24 rate steps (0.5, 1 and 2 rad/s,
// both senses, about random table axes), sample counts varying 500–4000 so that the rows'
// weights differ; static gyro rows at MEMS noise do not resolve Earth rate (see rows below).
struct MemsCase {
  TriadTruth acc, gyro;
  Positions pos;
};

MemsCase mems_case(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  MemsCase c;
  c.acc = random_truth(rng, 0.05, 0.12, 0.01, 0.02, 1e-3, 5e-3);
  c.gyro = random_truth(rng, 0.01, 0.02, 0.01, 0.02, 1e-3, 5e-3);
  const double g = normal_gravity_mps2(kLat, 0.0);
  std::uniform_int_distribution<int> samples(500, 4000);
  std::normal_distribution<double> nd(0.0, 1.0);
  Grade grade{0.02, 0.005, 1000};
  for (int i = 0; i < 24; ++i) {
    grade.samples = samples(rng);
    c.pos.push_back(static_position(rng, i, random_attitude(rng), c.acc, c.gyro, g, kLat, grade));
  }
  const double rates[3] = {0.5, 1.0, 2.0};
  for (int i = 0; i < 24; ++i) {
    grade.samples = samples(rng);
    const Eigen::Vector3d axis = Eigen::Vector3d(nd(rng), nd(rng), nd(rng)).normalized();
    const double rate = rates[i % 3] * (i % 2 ? -1.0 : 1.0);
    c.pos.push_back(
        rate_position(rng, 100 + i, random_attitude(rng), axis, rate, c.gyro, kLat, grade));
  }
  return c;
}

// The rows the scalar method uses for the CRB: static for acc, rate rows for the gyro.
Matrix9d crb_of(const MemsCase& c, bool acc, double lat) {
  std::vector<Eigen::Vector3d> x;
  std::vector<Eigen::Matrix3d> cov;
  const double g = normal_gravity_mps2(lat, 0.0);
  const double phi = lat * kDegToRad;
  const Eigen::Vector3d omega_enu(0.0, kEarthRate_radps * std::cos(phi),
                                  kEarthRate_radps * std::sin(phi));
  for (const auto& p : c.pos) {
    const Eigen::Matrix3d A = dcm_from_quaternion(p.q_encoder);
    if (acc && p.kind == StepKind::static_step) {
      x.push_back(A * Eigen::Vector3d(0, 0, g));
      cov.push_back(Eigen::Matrix3d(p.acc_std_mps2->cwiseAbs2().asDiagonal()) / p.samples);
    } else if (!acc && p.kind == StepKind::rate_step) {
      const Eigen::Vector3d n_body = p.rate_body_radps.normalized();
      const Eigen::Vector3d n_enu = A.transpose() * n_body;
      x.push_back((p.rate_body_radps.norm() + omega_enu.dot(n_enu)) * n_body);
      cov.push_back(Eigen::Matrix3d(p.gyro_std_radps->cwiseAbs2().asDiagonal()) / p.samples);
    }
  }
  return scalar_crb(acc ? c.acc : c.gyro, x, cov);
}

}  // namespace

TEST(Calibrate, MemsNoisyWithinSigmaAndNearCramerRao) {
  for (std::uint64_t seed = 100; seed < 104; ++seed) {
    const MemsCase c = mems_case(seed);
    const CalibrationResult r = calibrate(c.pos, options(Method::nonlinear));
    for (bool acc : {true, false}) {
      const TriadEstimate& t = acc ? r.accelerometer : r.gyroscope;
      ASSERT_TRUE(t.identifiable) << t.reason;
      EXPECT_EQ(t.rank, 9);
      EXPECT_FALSE(t.sigma_from_residuals);
      // Accelerometer: the 24 static rows. Gyroscope: the 24 rate rows, and the 24 static rows
      // (noise of the mean 1.1–3 Earth rates) through the unbiased squared-norm residual —
      // all of them, or none where the fit's second-order terms exceed their limit
      // (nonlinear_scalar.hpp; test_squared_rows.cpp checks both regimes).
      if (acc)
        EXPECT_EQ(t.rows, 24);
      else
        EXPECT_TRUE(t.rows == 24 || t.rows == 48) << t.rows;
      const Vector9d truth = (acc ? c.acc : c.gyro).theta();
      const Matrix9d crb = crb_of(c, acc, kLat);
      for (int i = 0; i < 9; ++i) {
        // 5σ: a Gaussian estimate is outside with probability 6e-7 per entry.
        EXPECT_LT(std::abs(t.theta(i) - truth(i)), 5 * t.sigma(i))
            << (acc ? "acc " : "gyro ") << kParameterNames[i] << " seed " << seed;
        const double ratio = t.sigma(i) / std::sqrt(crb(i, i));
        EXPECT_GT(ratio, 1 / 2.5) << kParameterNames[i];
        EXPECT_LT(ratio, 2.5) << kParameterNames[i];
      }
    }
  }
}

// The reported sigma against the spread of 400 noisy repetitions of the same plan and truth.
// The sample standard deviation of 400 draws is within ±4·(1/√800) = ±14 % of the true one
// (4σ), so the ratio must lie in [0.8, 1.25]; the mean error within 4·spread/√400.
TEST(Calibrate, MonteCarloSpreadMatchesReportedSigma) {
  const MemsCase base = mems_case(7);
  std::mt19937_64 rng(77);
  constexpr int kTrials = 400;
  Eigen::MatrixXd est_acc(kTrials, 9), est_gyro(kTrials, 9);
  Vector9d sig_acc = Vector9d::Zero(), sig_gyro = Vector9d::Zero();
  const double g = normal_gravity_mps2(kLat, 0.0);
  const double phi = kLat * kDegToRad;
  const Eigen::Vector3d omega_enu(0.0, kEarthRate_radps * std::cos(phi),
                                  kEarthRate_radps * std::sin(phi));
  for (int k = 0; k < kTrials; ++k) {
    Positions pos = base.pos;
    for (auto& p : pos) {  // fresh noise on the noise-free means of the same positions
      const Eigen::Matrix3d A = dcm_from_quaternion(p.q_encoder);
      const double s = std::sqrt(static_cast<double>(p.samples));
      if (p.kind == StepKind::static_step) {
        p.acc_mean_mps2 =
            base.acc.measure(A * Eigen::Vector3d(0, 0, g)) + gaussian3(rng, *p.acc_std_mps2 / s);
        p.gyro_mean_radps =
            base.gyro.measure(A * omega_enu) + gaussian3(rng, *p.gyro_std_radps / s);
      } else {
        const Eigen::Vector3d n_body = p.rate_body_radps.normalized();
        const Eigen::Vector3d x =
            (p.rate_body_radps.norm() + omega_enu.dot(A.transpose() * n_body)) * n_body;
        p.gyro_mean_radps = base.gyro.measure(x) + gaussian3(rng, *p.gyro_std_radps / s);
      }
    }
    const CalibrationResult r = calibrate(pos, options(Method::nonlinear));
    est_acc.row(k) = r.accelerometer.theta.transpose();
    est_gyro.row(k) = r.gyroscope.theta.transpose();
    sig_acc += r.accelerometer.sigma / kTrials;
    sig_gyro += r.gyroscope.sigma / kTrials;
  }
  for (bool acc : {true, false}) {
    const Eigen::MatrixXd& e = acc ? est_acc : est_gyro;
    const Vector9d& sig = acc ? sig_acc : sig_gyro;
    const Vector9d truth = (acc ? base.acc : base.gyro).theta();
    const Eigen::RowVectorXd mean = e.colwise().mean();
    for (int i = 0; i < 9; ++i) {
      const double spread = std::sqrt((e.col(i).array() - mean(i)).square().sum() / (kTrials - 1));
      EXPECT_GT(spread / sig(i), 0.8) << (acc ? "acc " : "gyro ") << kParameterNames[i];
      EXPECT_LT(spread / sig(i), 1.25) << (acc ? "acc " : "gyro ") << kParameterNames[i];
      EXPECT_LT(std::abs(mean(i) - truth(i)), 4 * spread / std::sqrt(kTrials))
          << kParameterNames[i];
    }
  }
}

// Acceptance: the classic 6 positions (each axis up and down) cannot separate the pairs:
// rank 6, the three pairs named, biases and scale errors still right. With pairs of 1e-3 in
// the truth, leaving them out changes |P e_k| only at second order (p²/8 ~ 1e-7).
TEST(Calibrate, SixPositionsRankSixPairsUnobservable) {
  std::mt19937_64 rng(6);
  const TriadTruth acc = random_truth(rng, 1e-3, 5e-3, 1e-4, 1e-3, 1e-4, 1e-3);
  const TriadTruth gyro = random_truth(rng, 1e-8, 5e-8, 1e-4, 1e-3, 1e-4, 1e-3);
  const double g = normal_gravity_mps2(kLat, 0.0);
  // Body axis k up or down: A maps Up to ±e_k.
  const Quaternion qs[6] = {quaternion_from_euler_krylov(0, 0, 0),
                            quaternion_from_euler_krylov(0, kDegToRad * 180, 0),
                            quaternion_from_euler_krylov(0, kDegToRad * 90, 0),
                            quaternion_from_euler_krylov(0, kDegToRad * -90, 0),
                            quaternion_from_euler_krylov(0, 0, kDegToRad * 90),
                            quaternion_from_euler_krylov(0, 0, kDegToRad * -90)};
  Positions pos;
  for (int i = 0; i < 6; ++i) pos.push_back(static_position(rng, i, qs[i], acc, gyro, g, kLat, {}));
  for (Method m : {Method::linear, Method::nonlinear}) {
    const TriadEstimate t = calibrate(pos, options(m)).accelerometer;
    EXPECT_EQ(t.rank, 6);
    ASSERT_EQ(t.unobservable.size(), 3u);
    for (const char* pair : {"nonorthogonality.xy", "nonorthogonality.xz", "nonorthogonality.yz"})
      EXPECT_THAT(t.unobservable, ::testing::Contains(pair)) << pair;
    const Vector9d truth = acc.theta();
    for (int i = 0; i < 6; ++i) {
      EXPECT_TRUE(t.estimated[i]);
      const double tol = m == Method::linear ? 2e-6 : 1e-6;
      EXPECT_NEAR(t.theta(i) / (i < 3 ? g : 1.0), truth(i) / (i < 3 ? g : 1.0), tol)
          << kParameterNames[i];
    }
    for (int i = 6; i < 9; ++i) EXPECT_FALSE(t.estimated[i]);
  }
}

// Stand-angle errors in the commanded attitude — a 30″ tilt of the table (about East) and
// 10″ random per position — spoil the attitude-based fits with commanded angles but not with
// encoder angles; the nonlinear estimate is attitude-free and the same for both. Symmetric
// truth so that the linear fit with exact angles is exact to ~1e-8 (see above); a 1.5e-4 rad
// error moves the linear estimate by ~ε·|θ| ≈ 1e-6 and the vector one by ~ε.
TEST(Calibrate, CommandedAngleErrorsReachOnlyAttitudeBasedFits) {
  std::mt19937_64 rng(30);
  TriadTruth acc = random_truth(rng, 1e-3 * 9.81, 2e-3 * 9.81, 1e-4, 1e-3, 1e-4, 1e-3);
  acc.M = (0.5 * (acc.M + acc.M.transpose())).eval();
  const double g = normal_gravity_mps2(kLat, 0.0);
  std::normal_distribution<double> n(0.0, 1.0);
  const Eigen::Matrix3d tilt = rotation_about(Eigen::Vector3d::UnitX(), 30 * kArcsecToRad);
  Positions pos;
  for (int i = 0; i < 24; ++i) {
    Position p = static_position(rng, i, random_attitude(rng), acc, acc, g, kLat, {});
    const Eigen::Matrix3d A = dcm_from_quaternion(p.q_encoder);
    // v_body = A · v_enu; the commanded attitude believes the ENU frame turned by R:
    // A_cmd = A · R, R = tilt · random.
    const Eigen::Matrix3d R =
        tilt * rotation_about(Eigen::Vector3d(n(rng), n(rng), n(rng)), 10 * kArcsecToRad);
    p.q_commanded = quaternion_from_dcm(A * R);
    pos.push_back(p);
  }
  const Vector9d truth = acc.theta();
  const auto err_of = [&](Method m, AttitudeSource a) {
    const double e = normalised_error(calibrate(pos, options(m, a)).accelerometer, truth, g)
                         .cwiseAbs()
                         .maxCoeff();
    std::printf("%d %d %g\n", static_cast<int>(m), static_cast<int>(a), e);
    return e;
  };
  EXPECT_LT(err_of(Method::linear, AttitudeSource::encoder), 1e-7);
  EXPECT_GT(err_of(Method::linear, AttitudeSource::commanded), 3e-7);
  EXPECT_LT(err_of(Method::vector, AttitudeSource::encoder), 1e-9);
  EXPECT_GT(err_of(Method::vector, AttitudeSource::commanded), 3e-5);
  EXPECT_LT(err_of(Method::nonlinear, AttitudeSource::encoder), 1e-9);
  EXPECT_LT(err_of(Method::nonlinear, AttitudeSource::commanded), 1e-9);
}

// A row taken before the table settled (0.05 m/s² off) is flagged by index; the others not.
TEST(Calibrate, UnsettledRowIsFlagged) {
  const MemsCase c = mems_case(3);
  Positions pos = c.pos;
  pos[5].acc_mean_mps2 += Eigen::Vector3d(0.03, -0.03, 0.03);
  for (Method m : {Method::nonlinear, Method::vector}) {
    const TriadEstimate t = calibrate(pos, options(m)).accelerometer;
    ASSERT_EQ(t.outlier_rows.size(), 1u) << static_cast<int>(m);
    EXPECT_EQ(t.outlier_rows[0], pos[5].index);
  }
  // The linear model itself misfits at MEMS magnitudes by O(|W|·|M|) ≈ 1e-4 g, comparable
  // to the noise, so more rows may be flagged; the unsettled one must be among them.
  const TriadEstimate l = calibrate(pos, options(Method::linear)).accelerometer;
  EXPECT_NE(std::find(l.outlier_rows.begin(), l.outlier_rows.end(), pos[5].index),
            l.outlier_rows.end());
  EXPECT_TRUE(calibrate(c.pos, options(Method::nonlinear)).accelerometer.outlier_rows.empty());
}

TEST(Calibrate, GyroscopeNeedsLatitude) {
  const MemsCase c = mems_case(4);
  SolveOptions o = options(Method::nonlinear);
  o.latitude_known = false;
  const CalibrationResult r = calibrate(c.pos, o);
  EXPECT_TRUE(r.accelerometer.identifiable);
  EXPECT_FALSE(r.gyroscope.identifiable);
  EXPECT_NE(r.gyroscope.reason.find("latitude"), std::string::npos);
}

TEST(Calibrate, CommandedAnglesMissingIsReported) {
  MemsCase c = mems_case(5);
  c.pos[2].q_commanded.reset();
  const CalibrationResult r = calibrate(c.pos, options(Method::linear, AttitudeSource::commanded));
  EXPECT_FALSE(r.accelerometer.identifiable);
  EXPECT_NE(r.accelerometer.reason.find("position 2"), std::string::npos);
}

// Navigation grade: static gyro rows with noise small against Earth rate are kept next to
// rate rows (they resolve Ω); MEMS-noisy ones are not (MemsNoisy…: rows == 24).
TEST(Calibrate, ResolvedEarthRateRowsAreKept) {
  std::mt19937_64 rng(8);
  const TriadTruth acc = random_truth(rng, 1e-3, 5e-3, 1e-4, 1e-3, 1e-4, 1e-3);
  const TriadTruth gyro = random_truth(rng, 1e-8, 5e-8, 1e-4, 1e-3, 1e-4, 1e-3);
  const double g = normal_gravity_mps2(kLat, 0.0);
  const Grade nav{1e-4, 1e-8, 1000};
  Positions pos;
  for (int i = 0; i < 12; ++i)
    pos.push_back(static_position(rng, i, random_attitude(rng), acc, gyro, g, kLat, nav));
  for (int i = 0; i < 12; ++i)
    pos.push_back(rate_position(rng, 50 + i, random_attitude(rng), Eigen::Vector3d::UnitZ(), 0.5,
                                gyro, kLat, nav));
  const TriadEstimate t = calibrate(pos, options(Method::nonlinear)).gyroscope;
  EXPECT_EQ(t.rows, 24);
}

// Single-triad positions (issue 14): the absent triad is not identifiable and says why, the
// present one is solved exactly as with both triads given (noise-free: within 1e-9).
TEST(Calibrate, AbsentTriadIsNotIdentifiable) {
  std::mt19937_64 rng(14);
  const TriadTruth acc = random_truth(rng, 1e-4 * 9.81, 1e-3 * 9.81, 1e-4, 1e-3, 1e-4, 1e-3);
  const TriadTruth gyro =
      random_truth(rng, 1e-4 * kEarthRate_radps, 1e-3 * kEarthRate_radps, 1e-4, 1e-3, 1e-4, 1e-3);
  const double g = normal_gravity_mps2(kLat, 0.0);
  Positions pos;
  for (int i = 0; i < 24; ++i)
    pos.push_back(static_position(rng, i, random_attitude(rng), acc, gyro, g, kLat, {}));
  for (Method m : {Method::linear, Method::nonlinear, Method::vector}) {
    Positions acc_only = pos, gyro_only = pos;
    for (auto& p : acc_only) p.has_gyro = false;
    for (auto& p : gyro_only) p.has_acc = false;
    const CalibrationResult a = calibrate(acc_only, options(m));
    const CalibrationResult b = calibrate(gyro_only, options(m));
    EXPECT_FALSE(a.gyroscope.identifiable);
    EXPECT_EQ(a.gyroscope.reason, "no gyroscope columns (gyro_x, gyro_y, gyro_z)");
    EXPECT_FALSE(b.accelerometer.identifiable);
    EXPECT_EQ(b.accelerometer.reason, "no accelerometer columns (acc_x, acc_y, acc_z)");
    ASSERT_TRUE(a.accelerometer.identifiable && b.gyroscope.identifiable);
    if (m == Method::linear) continue;  // the linear fit is first order (see above)
    EXPECT_LT(normalised_error(a.accelerometer, acc.theta(), g).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_LT(normalised_error(b.gyroscope, gyro.theta(), kEarthRate_radps).cwiseAbs().maxCoeff(),
              1e-9);
  }
}
