// plan-check's expected sigma is what the calibration core then delivers: a seeded
// Monte-Carlo of noisy sessions of the demo plan on the reference stand, solved by
// calibration::calibrate, has the spread plan-check predicted, from the same rows.
#include <gtest/gtest.h>

#include <cstdio>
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

namespace {

constexpr double kRate_hz = 100.0;

// Means with white noise σ = density/√T, stated in the file's way: std of the samples at
// 100 Hz and their count, so that the solver weights by the same σ.
calibration::Positions noisy(calibration::Positions p, const std::vector<plans::NominalStep>& steps,
                             const plans::NoiseDensities& noise, std::mt19937_64& rng) {
  std::normal_distribution<double> n01;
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
  return p;
}

calibration::CalibrationResult solve(const calibration::Positions& p,
                                     const calibration::Site& site) {
  calibration::SolveOptions o;
  o.method = calibration::Method::nonlinear;
  o.site = site;
  o.latitude_known = true;
  return calibration::calibrate(p, o);
}

}  // namespace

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

  std::mt19937_64 rng(7);
  constexpr int kRuns = 400;
  std::array<std::vector<double>, 2> est;  // [triad] → kRuns × 9
  for (int run = 0; run < kRuns; ++run) {
    const auto r = solve(noisy(clean, steps, noise, rng), stand.site);
    // The same rows: the demo's 12 static gyroscope rows (σ of the mean 0.7 Earth rate) enter
    // the solver through the squared-norm residual, and plan-check counts them too.
    ASSERT_EQ(r.accelerometer.rows, check.accelerometer.rows);
    ASSERT_EQ(r.gyroscope.rows, check.gyroscope.rows);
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
      std::printf("%-34s plan-check %10.3e  Monte-Carlo %10.3e  ratio %.3f\n", name.c_str(),
                  c.sigma(k), std::sqrt(var), ratio);
      EXPECT_NEAR(ratio, 1.0, 0.15) << name;
    }
  }
}

// Where the solver leaves the squared rows out (its second-order limit, 10 %: rate steps too
// short to pin the bias well inside Earth rate, docs/calibration.md §5), plan-check predicts
// the same rows and says so; with the demo's own rate steps, or longer ones, both keep them.
// The solver decides on each noisy session at its own start estimate, plan-check once at the
// truth, so near the limit a session may go either way: the cases are on either side of it by
// the share stated (the demo's own, 0.06, as it is), and every seeded session must agree.
TEST(PlanSigma, PlanCheckAndSolverUseTheSameGyroscopeRows) {
  const std::string src = CALSTAND_SOURCE_DIR;
  const auto stand = config::load_stand_config(src + "/config/standd.example.toml");
  const auto chain = config::make_stand_chain(stand);
  const auto plan = plans::parse_plan(config::read_text_file(src + "/plans/demo.toml"), "demo");
  const auto noise = plans::noise_densities(stand);
  const double g = calibration::site_gravity_mps2(stand.site);
  const auto truth = plans::paper_truth(g, 120.0 * calibration::kDegToRad);
  // Rate steps whose means average over a fraction of their revolutions' time (only the noise
  // model sees it), the rows each case must use, and where its second-order share lies.
  struct Case {
    double rate_fraction;
    int rows;
    double share_low, share_high;
  };
  for (const auto& [rate_fraction, rows, share_low, share_high] :
       {Case{4.0, 24, 0.0, 0.03}, Case{1.0, 24, 0.0, 0.08}, Case{0.1, 12, 0.2, 1e9},
        Case{0.02, 12, 0.2, 1e9}}) {
    auto steps = plans::nominal_steps(plan, chain);
    for (auto& s : steps)
      if (s.kind == plans::StepKind::rate_step) s.dwell_s *= rate_fraction;
    const auto check = plans::check_plan(plan, steps, stand.site, noise);
    EXPECT_EQ(check.gyroscope.rows, rows) << rate_fraction;
    std::printf("rate steps at %.2f of their time: second-order share %.3f, %d rows\n",
                rate_fraction, check.gyroscope.second_order_share, check.gyroscope.rows);
    EXPECT_GT(check.gyroscope.second_order_share, share_low) << rate_fraction;
    EXPECT_LT(check.gyroscope.second_order_share, share_high) << rate_fraction;
    EXPECT_NE(
        check.gyroscope.note.find(rows == 24 ? "through the squared-norm residual" : "left out"),
        std::string::npos)
        << check.gyroscope.note;
    const calibration::Positions clean =
        plans::synthetic_positions(steps, chain, std::vector<double>(2, 0.0), truth, stand.site);
    std::mt19937_64 rng(14);
    for (int run = 0; run < 50; ++run)
      ASSERT_EQ(solve(noisy(clean, steps, noise, rng), stand.site).gyroscope.rows, rows)
          << rate_fraction << " run " << run;
  }
}
