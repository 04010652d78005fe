// MEMS gyroscope static rows whose noise of the mean does not resolve Earth rate (issue 14
// item 2): they enter the nonlinear fit through the unbiased squared-norm residual. Seeded
// Monte-Carlo over fresh noise on one plan and truth, against bounds the test derives itself
// (bounds.hpp): the estimate stays unbiased, its reported sigma matches the spread, and the
// spread drops from the rate-rows-only fit's to the bound the squared-norm residual can reach,
// close to the Cramér–Rao bound of the vector observations for an attitude-free method.
#include <gtest/gtest.h>

#include <cstdio>
#include <random>

#include "bounds.hpp"
#include "calibration/calibrate.hpp"
#include "sim_truth.hpp"

using namespace calstand::calibration;
using namespace calstand::calibration::test;

namespace {

constexpr int kTrials = 1000;

struct Plan {
  TriadTruth gyro;
  Positions pos;                     // gyroscope only
  std::vector<Eigen::Vector3d> x;    // reference of each position
  std::vector<Eigen::Matrix3d> cov;  // true covariance of each mean
  std::vector<bool> is_static;
};

Eigen::Vector3d earth_enu() {
  const double phi = kLat * kDegToRad;
  return {0.0, kEarthRate_radps * std::cos(phi), kEarthRate_radps * std::sin(phi)};
}

// The issue's measurement: 36 static rows whose noise of the mean is `noise_to_earth_rate` of
// Ω per axis, and 32 rate steps (0.5–2 rad/s, both senses, random axes, 10 s at 1 kHz), a MEMS
// gyroscope (bias 0.01–0.02 rad/s, scale 1–2 %, δ 1–5 mrad; 3.5 mrad/s a sample).
Plan issue_plan(double noise_to_earth_rate, int rate_samples) {
  std::mt19937_64 rng(1414);
  Plan p;
  p.gyro = random_truth(rng, 0.01, 0.02, 0.01, 0.02, 1e-3, 5e-3);
  const double sd = 0.0035;
  const int static_samples =
      static_cast<int>(std::lround(std::pow(sd / (noise_to_earth_rate * kEarthRate_radps), 2)));
  std::normal_distribution<double> nd(0.0, 1.0);
  const TriadTruth none;
  for (int i = 0; i < 36; ++i)
    p.pos.push_back(static_position(rng, i, random_attitude(rng), none, p.gyro, 9.81, kLat,
                                    {0.0, sd, static_samples}));
  for (int i = 0; i < 32; ++i) {
    const Eigen::Vector3d axis = Eigen::Vector3d(nd(rng), nd(rng), nd(rng)).normalized();
    const double rate = (0.5 + 0.5 * (i % 4)) * (i % 2 ? -1.0 : 1.0);
    p.pos.push_back(rate_position(rng, 100 + i, random_attitude(rng), axis, rate, p.gyro, kLat,
                                  {0.0, sd, rate_samples}));
  }
  for (auto& q : p.pos) {
    q.has_acc = false;
    q.gyro_std_radps = Eigen::Vector3d::Constant(sd);
    const Eigen::Matrix3d A = dcm_from_quaternion(q.q_encoder);
    if (q.kind == StepKind::static_step) {
      p.x.push_back(A * earth_enu());
    } else {
      const Eigen::Vector3d n = q.rate_body_radps.normalized();
      p.x.push_back((q.rate_body_radps.norm() + earth_enu().dot(A.transpose() * n)) * n);
    }
    p.cov.push_back(Eigen::Matrix3d::Identity() * sd * sd / q.samples);
    p.is_static.push_back(q.kind == StepKind::static_step);
  }
  return p;
}

struct MonteCarlo {
  Vector9d mean_error, spread, reported;
  int rows = 0;
};

// Fresh noise on the noise-free means; `static_noise_stated` false removes the static rows'
// *_std, which leaves them out (the fit before issue 14: rate rows only).
MonteCarlo run(const Plan& plan, bool static_noise_stated, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  SolveOptions o;
  o.site.latitude_deg = kLat;
  o.latitude_known = true;
  Eigen::MatrixXd est(kTrials, 9);
  MonteCarlo mc;
  mc.reported.setZero();
  for (int k = 0; k < kTrials; ++k) {
    Positions pos = plan.pos;
    for (std::size_t i = 0; i < pos.size(); ++i) {
      pos[i].gyro_mean_radps =
          plan.gyro.measure(plan.x[i]) + gaussian3(rng, plan.cov[i].diagonal().cwiseSqrt());
      if (plan.is_static[i] && !static_noise_stated) pos[i].gyro_std_radps.reset();
    }
    const TriadEstimate t = calibrate(pos, o).gyroscope;
    est.row(k) = t.theta.transpose();
    mc.reported += t.sigma / kTrials;
    mc.rows = t.rows;
  }
  const Eigen::RowVectorXd mean = est.colwise().mean();
  for (int i = 0; i < 9; ++i) {
    mc.spread(i) = std::sqrt((est.col(i).array() - mean(i)).square().sum() / (kTrials - 1));
    mc.mean_error(i) = mean(i) - plan.gyro.theta()(i);
  }
  return mc;
}

Vector9d sqrt_diag(const Matrix9d& m) { return m.diagonal().cwiseSqrt(); }

}  // namespace

TEST(SquaredRows, IssueMeasurementUnbiasedHonestAndAtTheBound) {
  const Plan plan = issue_plan(0.27, 10000);
  const MonteCarlo before = run(plan, false, 1);
  const MonteCarlo after = run(plan, true, 2);
  EXPECT_EQ(before.rows, 32);
  EXPECT_EQ(after.rows, 68);

  std::vector<Eigen::Vector3d> x_rate;
  std::vector<Eigen::Matrix3d> cov_rate;
  for (std::size_t i = 0; i < plan.x.size(); ++i)
    if (!plan.is_static[i]) x_rate.push_back(plan.x[i]), cov_rate.push_back(plan.cov[i]);
  const Vector9d crb_free = sqrt_diag(attitude_free_crb(plan.gyro, plan.x, plan.cov));
  const Vector9d crb_known = sqrt_diag(known_attitude_crb(plan.gyro, plan.x, plan.cov));
  const Vector9d reachable =
      sqrt_diag(norm_moment_bound(plan.gyro, plan.x, plan.cov, plan.is_static));
  const Vector9d rate_only = sqrt_diag(attitude_free_crb(plan.gyro, x_rate, cov_rate));

  // A sample standard deviation of kTrials Gaussian draws is within ±4/√(2·kTrials) = ±9 %
  // of the true one (4 sigma). Unbiased: the mean error within 3 of its standard errors,
  // spread/√kTrials (measured: at most 1.23 for every parameter of both fits).
  const double r = 4.0 / std::sqrt(2.0 * kTrials);
  std::printf("%-20s %10s %10s %10s %10s | %10s %10s %10s\n", "parameter", "CRB known", "CRB free",
              "reachable", "rate-only", "before", "after", "reported");
  for (int i = 0; i < 9; ++i) {
    const char* name = kParameterNames[i];
    std::printf("%-20s %10.3e %10.3e %10.3e %10.3e | %10.3e %10.3e %10.3e\n", name, crb_known(i),
                crb_free(i), reachable(i), rate_only(i), before.spread(i), after.spread(i),
                after.reported(i));
    for (const MonteCarlo* mc : {&before, &after}) {
      EXPECT_LT(std::abs(mc->mean_error(i)), 3 * mc->spread(i) / std::sqrt(kTrials)) << name;
      EXPECT_NEAR(mc->reported(i) / mc->spread(i), 1.0, r) << name;
    }
    // The bounds are ordered as they must be: knowing the attitude can only help, and the
    // squared-norm residual cannot beat the attitude-free bound.
    EXPECT_LE(crb_known(i), crb_free(i) * (1 + 1e-9)) << name;
    EXPECT_LE(crb_free(i), reachable(i) * (1 + 1e-9)) << name;
    // The fit reaches what the squared-norm residual can reach, and no estimator beats the CRB.
    EXPECT_NEAR(after.spread(i) / reachable(i), 1.0, r) << name;
    EXPECT_GT(after.spread(i), crb_free(i) * (1 - r)) << name;
    EXPECT_NEAR(before.spread(i) / rate_only(i), 1.0, r) << name;
  }
  // What the static rows buy: the gyroscope bias. The rate-rows-only fit is 1.3–2.4× the
  // attitude-free bound there (the issue's measurement; here 2.15–3.13); with the static rows
  // it is within 10 % of it (the squared-norm residual's efficiency at 27 % noise,
  // bounds.hpp; measured 1.01–1.06). The stated figure: the fit's spread is below
  // kBoundRatio × the bound, which the rate-rows-only fit fails by far; 1.2 leaves room for
  // the ±9 % of a 1,000-draw spread on top of the 4 % the squared residual cannot reach.
  constexpr double kBoundRatio = 1.2;
  for (int i = 0; i < 9; ++i) {
    std::printf("%-20s mean error / standard error: before %+.2f, after %+.2f\n",
                kParameterNames[i], before.mean_error(i) / (before.spread(i) / std::sqrt(kTrials)),
                after.mean_error(i) / (after.spread(i) / std::sqrt(kTrials)));
  }
  for (int i = 0; i < 3; ++i) {
    std::printf("%-20s spread / attitude-free CRB: before %.2f, after %.2f\n", kParameterNames[i],
                before.spread(i) / crb_free(i), after.spread(i) / crb_free(i));
    EXPECT_GT(before.spread(i) / crb_free(i), kBoundRatio) << kParameterNames[i];
    EXPECT_LT(after.spread(i) / crb_free(i), kBoundRatio) << kParameterNames[i];
    EXPECT_LT(after.spread(i), before.spread(i) * (1 - 2 * r)) << kParameterNames[i];
    EXPECT_LT(reachable(i) / crb_free(i), 1.1) << kParameterNames[i];
  }
}

// Weak rate steps (0.2 s each) next to static rows at one Earth rate of noise: the static rows
// would carry most of what is known about B, the fit's uncertainty of B is then ~½ Earth rate
// and the squared residual's second-order terms add over 10 % to a variance (the limit,
// nonlinear_scalar.hpp): the rows are left out, and the estimate and its sigma stay those of
// the rate rows (unbiased, honest) — as in the mid case (2.5 s steps), where they are kept.
TEST(SquaredRows, LeftOutBeyondTheSecondOrderLimit) {
  const double r = 4.0 / std::sqrt(2.0 * kTrials);
  for (const auto& [rate_samples, rows] : {std::pair{200, 32}, std::pair{2500, 68}}) {
    const Plan plan = issue_plan(1.0, rate_samples);
    const MonteCarlo mc = run(plan, true, 3);
    EXPECT_EQ(mc.rows, rows);
    for (int i = 0; i < 9; ++i) {
      EXPECT_LT(std::abs(mc.mean_error(i)), 4 * mc.spread(i) / std::sqrt(kTrials))
          << rate_samples << " " << kParameterNames[i];
      EXPECT_NEAR(mc.reported(i) / mc.spread(i), 1.0, r)
          << rate_samples << " " << kParameterNames[i];
    }
  }
}
