// The EKF calibrator against batch least squares on the same simulated sessions, the
// shaping filters against their closed forms, and the daemon-facing API.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "calibration/noise/ekf_calibrator.hpp"
#include "calibration/noise/shaping_filter.hpp"
#include "tests/noise/session_sim.hpp"
#include "tests/noise/synthetic.hpp"

using namespace calstand::noise;
using calstand::calibration::Vector9d;

namespace {

EkfOptions options_for(const sim::SessionSpec& s, bool with_model) {
  EkfOptions o;
  o.sample_rate_hz = s.rate_hz;
  o.gravity_mps2 = s.g;
  if (with_model)
    for (auto& t : o.acc_noise) {
      t.white = s.white;
      t.random_walk = s.random_walk;
    }
  return o;
}

}  // namespace

TEST(ShapingFilter, GaussMarkovMatchesTheFlickerFloorAtItsTau) {
  NoiseTerms t;
  t.bias_instability = 2e-4;
  t.bias_instability_tau_s = 40.0;
  const ChannelShapingFilter f(t);
  ASSERT_TRUE(f.has_gauss_markov());
  // The GM's Allan variance peaks at τ_B with the flicker value (2 ln2/π)B².
  const double flicker =
      2 * std::numbers::ln2 / std::numbers::pi * t.bias_instability * t.bias_instability;
  EXPECT_NEAR(gauss_markov_avar(f.gm_variance(), f.gm_corr_time_s(), 40.0), flicker,
              1e-9 * flicker);
  EXPECT_LT(gauss_markov_avar(f.gm_variance(), f.gm_corr_time_s(), 30.0), flicker);
  EXPECT_LT(gauss_markov_avar(f.gm_variance(), f.gm_corr_time_s(), 55.0), flicker);
  // Discretisation: stationary variance preserved for any dt.
  for (double dt : {0.01, 1.0, 100.0}) {
    const ScalarStateModel m = f.gauss_markov(dt);
    EXPECT_NEAR(m.phi * m.phi * f.gm_variance() + m.qd, f.gm_variance(), 1e-15);
  }
}

TEST(ShapingFilter, SimulatedGaussMarkovHasTheClosedFormAllanVariance) {
  // Simulate the discrete GM at 10 Hz and compare its overlapping ADEV with the closed form
  // at the peak. 2^20 samples = 29 h ≈ 900 T_c: at τ ≈ T_c the edf is ~ N/m · O(1) ≫ 100,
  // so 15 % on σ² is > 4 sd (√(2/edf) < 3 %).
  NoiseTerms t;
  t.bias_instability = 1e-3;
  t.bias_instability_tau_s = 200.0;
  const ChannelShapingFilter f(t);
  const double dt = 0.1;
  const ScalarStateModel m = f.gauss_markov(dt);
  std::mt19937_64 rng(9);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<double> y(1u << 20);
  double x = std::sqrt(f.gm_variance()) * g(rng);
  for (double& v : y) {
    v = x;
    x = m.phi * x + std::sqrt(m.qd) * g(rng);
  }
  const AllanCurve c = overlapping_adev(y.data(), y.size(), 1, 1.0 / dt);
  for (const AllanPoint& p : c.points)
    if (p.tau_s > 20 && p.tau_s < 2000) {
      const double model = gauss_markov_avar(f.gm_variance(), f.gm_corr_time_s(), p.tau_s);
      EXPECT_NEAR(p.avar / model, 1.0, 0.15) << p.tau_s;
    }
}

TEST(ShapingFilter, MeanVarianceOfADwell) {
  NoiseTerms t;
  t.white = 1e-3;
  t.quantization = 1e-4;
  t.random_walk = 1e-5;
  const ChannelShapingFilter f(t);
  EXPECT_NEAR(f.mean_variance(10.0, 1000), 1e-6 / 10 + 2e-8 / 100 + 1e-10 * 10 / 12, 1e-20);
  EXPECT_NEAR(f.sample_variance(0.01), 1e-6 / 0.01 + 2e-8 / 1e-4, 1e-15);
  // White noise only: the mean of n samples of sd N/√dt has variance N²/(n·dt).
  NoiseTerms w;
  w.white = 2e-3;
  EXPECT_NEAR(ChannelShapingFilter(w).mean_variance(5.0, 500),
              ChannelShapingFilter(w).sample_variance(0.01) / 500, 1e-18);
}

TEST(Ekf, AgreesWithBatchLeastSquaresAtTheEndWithinItsSigma) {
  // White noise only: the EKF (iterated, weak prior) and batch GN solve the same weighted
  // problem, so they must agree to a small fraction of sigma; both must also cover the truth.
  sim::SessionSpec s;
  s.seed = 4;
  const sim::Truth truth = sim::default_truth();
  const auto steps = sim::simulate(s, truth);
  AccelerometerEkf ekf(options_for(s, true));
  EXPECT_EQ(ekf.state_size(), 9u);
  for (const auto& st : steps) ekf.add_step(st.samples, st.f_body, st.t_start_s);
  const sim::BatchResult b = sim::batch_ls(steps, steps.size(), s.white, s.rate_hz, s.g);
  const Vector9d se = ekf.sigma(), sb = b.sigma();
  for (int j = 0; j < 9; ++j) {
    // The prior (σ 1 m/s², 0.1) adds information ~1e-6 of the data's: the two differ by far
    // less than 0.1 σ; "within its sigma" is the bar, 0.1 σ is what we hold.
    EXPECT_NEAR(ekf.theta()(j), b.theta(j), 0.1 * se(j))
        << calstand::calibration::kParameterNames[j];
    EXPECT_NEAR(se(j) / sb(j), 1.0, 0.02) << j;
    EXPECT_NEAR(ekf.theta()(j), truth.theta(j), 4.0 * se(j)) << j;
  }
  const auto est = ekf.estimate();
  EXPECT_EQ(est.rank, 9);
  EXPECT_EQ(est.rows, 24);
  EXPECT_GT(est.condition_number, 1.0);
  // Residuals are the white noise of the means: ~N/√T = 3e-4 m/s² on each step.
  EXPECT_LT(est.residual_rms, 5 * s.white / std::sqrt(s.dwell_s));
}

TEST(Ekf, RandomWalkStatesKeepTheSigmaHonest) {
  // A bias random walk of K = 2e-4 m/s³/√Hz drifts ~K√600 s ≈ 5e-3 m/s² over the session —
  // ten times the white-noise sigma of a step mean. With the shaping states the EKF's sigma
  // accounts for it; without them (plain constant-bias model) the truth falls outside.
  sim::SessionSpec s;
  s.seed = 6;
  s.random_walk = 2e-4;
  const sim::Truth truth = sim::default_truth();
  int covered_with = 0, covered_without = 0;
  for (unsigned seed = 1; seed <= 10; ++seed) {
    s.seed = seed;
    const auto steps = sim::simulate(s, truth);
    AccelerometerEkf with(options_for(s, true));
    EkfOptions o = options_for(s, true);
    o.shaping_states = false;
    AccelerometerEkf without(o);
    EXPECT_EQ(with.state_size(), 12u);
    EXPECT_EQ(without.state_size(), 9u);
    for (const auto& st : steps) {
      with.add_step(st.samples, st.f_body, st.t_start_s);
      without.add_step(st.samples, st.f_body, st.t_start_s);
    }
    // Scale errors and pairs (not B, which the drift redefines) within 3σ, all nine at once.
    auto covered = [&](const AccelerometerEkf& e) {
      for (int j = 3; j < 9; ++j)
        if (std::abs(e.theta()(j) - truth.theta(j)) > 3.0 * e.sigma()(j)) return false;
      return true;
    };
    covered_with += covered(with);
    covered_without += covered(without);
  }
  // With honest sigmas, 6 parameters each inside 3σ: P ≈ 0.997⁶ ≈ 0.98 per session.
  EXPECT_GE(covered_with, 8);
  EXPECT_LT(covered_without, covered_with);
}

TEST(Ekf, SigmaShrinksAndEarlyStopTriggers) {
  sim::SessionSpec s;
  s.seed = 2;
  const auto steps = sim::simulate(s, sim::default_truth());
  AccelerometerEkf ekf(options_for(s, true));
  Vector9d targets = Vector9d::Constant(-1.0);
  targets(0) = 2e-4;  // bias.x below 0.2 mm/s²; others: no target
  EXPECT_FALSE(ekf.sigma_below(targets));
  double last = ekf.sigma()(0);
  int stopped_at = -1;
  for (std::size_t i = 0; i < steps.size(); ++i) {
    ekf.add_step(steps[i].samples, steps[i].f_body, steps[i].t_start_s);
    EXPECT_LE(ekf.sigma()(0), last * (1 + 1e-12));
    last = ekf.sigma()(0);
    if (stopped_at < 0 && ekf.sigma_below(targets)) stopped_at = static_cast<int>(i);
  }
  EXPECT_GE(stopped_at, 8);  // nine unknowns need nine steps at least
  EXPECT_LT(stopped_at, 24);
}

TEST(Ekf, BadInputIsRejectedWithoutChangingState) {
  EkfOptions o;
  EXPECT_THROW(AccelerometerEkf{o}, std::invalid_argument);
  o.sample_rate_hz = 100;
  AccelerometerEkf ekf(o);
  EXPECT_THROW(ekf.add_step({}, Eigen::Vector3d(0, 0, 9.8), 0.0), std::invalid_argument);
  EXPECT_THROW(ekf.add_step({Eigen::Vector3d(NAN, 0, 9.8)}, Eigen::Vector3d(0, 0, 9.8), 0.0),
               std::invalid_argument);
  EXPECT_EQ(ekf.steps(), 0);
  EXPECT_FALSE(ekf.estimate().identifiable);
  // Without a noise model the sample scatter is used.
  ekf.add_step({Eigen::Vector3d(0, 0, 9.81), Eigen::Vector3d(0.001, 0, 9.809)},
               Eigen::Vector3d(0, 0, 9.8), 0.0);
  EXPECT_EQ(ekf.steps(), 1);
  EXPECT_TRUE(ekf.theta().allFinite());
}
