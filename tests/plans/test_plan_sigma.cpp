// plan-check's expected sigma is what the calibration core then delivers: a seeded
// Monte-Carlo of noisy sessions of the demo plan on the reference stand, solved by
// calibration::calibrate, has the spread plan-check predicted.
#include <gtest/gtest.h>

#include <random>
#include <string>

#include "calibration/calibrate.hpp"
#include "config/load_config.hpp"
#include "config/make_stand_chain.hpp"
#include "config/read_text_file.hpp"
#include "planning/imu_truth.hpp"
#include "planning/noise_from_config.hpp"
#include "planning/plan_observability.hpp"

using namespace calstand;

TEST(PlanSigma, MonteCarloSpreadMatchesPlanCheck) {
  const std::string src = CALSTAND_SOURCE_DIR;
  const auto stand = config::load_stand_config(src + "/config/standd.example.toml");
  const auto chain = config::make_stand_chain(stand);
  const auto plan = plans::parse_plan(config::read_text_file(src + "/plans/demo.toml"), "demo");
  const auto noise = plans::noise_densities(stand);
  const auto steps = plans::nominal_steps(plan, chain);
  const auto check = plans::check_plan(plan, steps, stand.site, noise);
  ASSERT_TRUE(check.ok());

  const double g = calibration::site_gravity_mps2(stand.site);
  const auto truth = plans::paper_truth(g, 120.0 * calibration::kDegToRad);
  const calibration::Positions clean =
      plans::synthetic_positions(steps, chain, std::vector<double>(2, 0.0), truth, stand.site);

  // Means with white noise σ = density/√T, stated in the file's way: std of the samples at
  // 100 Hz and their count, so that the solver weights by the same σ.
  constexpr double kRate_hz = 100.0;
  std::mt19937_64 rng(7);
  std::normal_distribution<double> n01;
  constexpr int kRuns = 400;
  std::array<std::vector<double>, 2> est;  // [triad] → kRuns × 9
  for (int run = 0; run < kRuns; ++run) {
    calibration::Positions p = clean;
    for (size_t i = 0; i < p.size(); ++i) {
      const double T = steps[i].dwell_s;
      const double sa = noise.acc_mps2_per_rthz / std::sqrt(T);
      const double sg = noise.gyro_radps_per_rthz / std::sqrt(T);
      for (int k = 0; k < 3; ++k) {
        p[i].acc_mean_mps2(k) += sa * n01(rng);
        p[i].gyro_mean_radps(k) += sg * n01(rng);
      }
      p[i].samples = static_cast<int>(T * kRate_hz);
      p[i].acc_std_mps2 = Eigen::Vector3d::Constant(sa * std::sqrt(p[i].samples));
      p[i].gyro_std_radps = Eigen::Vector3d::Constant(sg * std::sqrt(p[i].samples));
    }
    calibration::SolveOptions o;
    o.method = calibration::Method::nonlinear;
    o.site = stand.site;
    o.latitude_known = true;
    const auto r = calibration::calibrate(p, o);
    ASSERT_EQ(r.accelerometer.rank, 9);
    ASSERT_EQ(r.gyroscope.rank, 9);
    for (int k = 0; k < 9; ++k) {
      est[0].push_back(r.accelerometer.theta(k));
      est[1].push_back(r.gyroscope.theta(k));
    }
  }
  for (int t = 0; t < 2; ++t) {
    const plans::TriadCheck& c = t == 0 ? check.accelerometer : check.gyroscope;
    for (int k = 0; k < 9; ++k) {
      double mean = 0, var = 0;
      for (int run = 0; run < kRuns; ++run) mean += est[t][9 * run + k] / kRuns;
      for (int run = 0; run < kRuns; ++run)
        var += std::pow(est[t][9 * run + k] - mean, 2) / (kRuns - 1);
      // The sample sd of 400 Gaussian draws has a relative sd of 1/√800 ≈ 3.5 %; 15 % is about
      // 4 of those, plus room for the first-order model behind plan-check (errors ~1e-3).
      const double ratio = std::sqrt(var) / c.sigma(k);
      const std::string name =
          std::string(t ? "gyroscope " : "accelerometer ") + calibration::kParameterNames[k];
      if (t == 1 && k < 3) {
        // The solver also uses the static gyroscope rows that plan-check leaves out (their
        // noise of the mean exceeds 5 % of Earth rate; since issue 14 they enter through the
        // unbiased squared-norm residual, docs/calibration.md §5): for the gyroscope bias,
        // which they inform, plan-check's sigma is an upper bound until it models them.
        EXPECT_LT(ratio, 1.15) << name;
      } else {
        EXPECT_NEAR(ratio, 1.0, 0.15) << name;
      }
    }
  }
}
