// The stand-angle sensitivity study against the paper's eq. 8, computed here independently:
// regressors written out by hand, the paper's least squares (eq. 4) by normal equations, and
// the perturbation formula
//   Δê = [E·Xᵀ + (XᵀX)⁻¹·ΔXᵀ + E·ΔXᵀ]·u,  E = (XᵀX + ΔXᵀX + XᵀΔX + ΔXᵀΔX)⁻¹ − (XᵀX)⁻¹
// (the paper prints E without its inverse; this is the exact difference of the two LS
// solutions) and its first-order part Δê₁ = (XᵀX)⁻¹(ΔXᵀ(u − Xê) − XᵀΔX·ê).
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "config/load_config.hpp"
#include "config/make_stand_chain.hpp"
#include "config/read_text_file.hpp"
#include "planning/nominal_steps.hpp"
#include "planning/sensitivity_study.hpp"
#include "tests/plans/example_stand.hpp"

using namespace calstand;
using Eigen::MatrixXd;
using Eigen::VectorXd;

namespace {

using planning_test::kSrc;

struct StudySetup {
  config::StandConfig stand = config::load_stand_config(kSrc + "/config/standd.example.toml");
  calibration::StandChain chain = config::make_stand_chain(stand);
  plans::Plan plan = plans::parse_plan(config::read_text_file(kSrc + "/plans/two-axis-24.toml"),
                                       "two-axis-24.toml");
  double g = calibration::site_gravity_mps2(stand.site);
  plans::ImuTruth truth = plans::paper_truth(g, 1.0);
};

// Paper's normalised accelerometer quantities for the plan's attitudes with every angle off
// by delta_deg: X (true attitudes), X_cmd (commanded ones), u (from the true specific force).
struct Design {
  MatrixXd X, X_cmd;
  VectorXd u;
};

Eigen::RowVectorXd regressor(const Eigen::Vector3d& v) {
  Eigen::RowVectorXd r(9);
  r << v.x(), v.y(), v.z(), v.x() * v.x(), v.y() * v.y(), v.z() * v.z(), v.x() * v.y(),
      v.x() * v.z(), v.y() * v.z();
  return r;
}

Design design(const StudySetup& s, double delta_deg) {
  const auto steps = plans::nominal_steps(s.plan, s.chain);
  Design d{MatrixXd(steps.size(), 9), MatrixXd(steps.size(), 9), VectorXd(steps.size())};
  const Eigen::Matrix3d IM = Eigen::Matrix3d::Identity() + s.truth.accelerometer.M;
  for (size_t i = 0; i < steps.size(); ++i) {
    std::vector<double> true_deg = steps[i].angles_deg;
    for (double& a : true_deg) a += delta_deg;
    const Eigen::Vector3d up_true = s.chain.dcm(true_deg).col(2);  // A·[0,0,1]
    const Eigen::Vector3d up_cmd = s.chain.dcm(steps[i].angles_deg).col(2);
    const Eigen::Vector3d y = IM * (s.g * up_true) + s.truth.accelerometer.B;
    d.X.row(i) = regressor(up_true);
    d.X_cmd.row(i) = regressor(up_cmd);
    d.u(i) = 0.5 * (y.squaredNorm() / (s.g * s.g) - 1.0);
  }
  return d;
}

VectorXd paper_ls(const MatrixXd& X, const VectorXd& u) {
  return (X.transpose() * X).inverse() * X.transpose() * u;  // eq. 4, as printed
}

// The study's accelerometer estimates in the paper's normalisation (bias / g).
struct StudyPair {
  VectorXd commanded = VectorXd(9), encoder = VectorXd(9);
};

StudyPair study_at(const StudySetup& s, double delta_arcsec) {
  plans::SensitivityOptions o;
  o.deltas_arcsec = {delta_arcsec};
  o.site = s.stand.site;
  StudyPair out;
  for (const auto& p : plans::run_sensitivity(s.plan, s.chain, s.truth, o)) {
    if (p.triad != calibration::Triad::accelerometer) continue;
    EXPECT_TRUE(p.estimated);
    const double scale = p.parameter < 3 ? s.g : 1.0;
    out.commanded(p.parameter) = p.estimate_commanded / scale;
    out.encoder(p.parameter) = p.estimate_encoder / scale;
  }
  return out;
}

}  // namespace

TEST(Sensitivity, EncoderSolutionIsThePapersLeastSquares) {
  const StudySetup s;
  const Design d = design(s, 10.0 / 3600);
  const VectorXd e = paper_ls(d.X, d.u);
  const StudyPair st = study_at(s, 10.0);
  // Values are ~1e-4; two LS solvers on a condition-3.6 design agree to ~1e-16 relative of
  // |u| ≈ 1e-3, so 1e-13 is a loose bound on rounding alone.
  EXPECT_LT((st.encoder - e).cwiseAbs().maxCoeff(), 1e-13);
  EXPECT_LT((st.commanded - paper_ls(d.X_cmd, d.u)).cwiseAbs().maxCoeff(), 1e-13);
}

TEST(Sensitivity, CommandedErrorFollowsEquation8) {
  const StudySetup s;
  for (double delta_arcsec : {2.0, 10.0, 30.0}) {
    SCOPED_TRACE(delta_arcsec);
    const Design d = design(s, delta_arcsec / 3600);
    const MatrixXd& X = d.X;
    const MatrixXd dX = d.X_cmd - d.X;
    const MatrixXd XtX_inv = (X.transpose() * X).inverse();
    const MatrixXd E =
        (X.transpose() * X + dX.transpose() * X + X.transpose() * dX + dX.transpose() * dX)
            .inverse() -
        XtX_inv;
    const VectorXd de_exact =
        (E * X.transpose() + XtX_inv * dX.transpose() + E * dX.transpose()) * d.u;
    const VectorXd e = XtX_inv * X.transpose() * d.u;
    const VectorXd de_first = XtX_inv * (dX.transpose() * (d.u - X * e) - X.transpose() * (dX * e));

    const StudyPair st = study_at(s, delta_arcsec);
    const VectorXd de_study = st.commanded - st.encoder;
    // Exact eq. 8: the same algebra, rounding only (|Δê| ~ 1e-8, rounding ~1e-18).
    EXPECT_LT((de_study - de_exact).cwiseAbs().maxCoeff(),
              1e-14 + 1e-9 * de_exact.cwiseAbs().maxCoeff());
    // First order: the neglected terms are O(Δ) relative to Δê₁; Δ ≤ 30" = 1.5e-4 rad, so
    // 2e-3 of the largest component leaves an order of magnitude of margin.
    EXPECT_LT((de_study - de_first).cwiseAbs().maxCoeff(), 2e-3 * de_first.cwiseAbs().maxCoeff());
    EXPECT_GT(de_first.cwiseAbs().maxCoeff(), 0.0);
  }
}

TEST(Sensitivity, CommandedErrorGrowsLinearlyEncoderStaysAtTheFloor) {
  const StudySetup s;
  plans::SensitivityOptions o;
  o.deltas_arcsec = {0.0, 20.0, 40.0, 60.0};
  o.site = s.stand.site;
  const auto points = plans::run_sensitivity(s.plan, s.chain, s.truth, o);
  // points: Δ-major, 18 per Δ (9 accelerometer, 9 gyroscope).
  ASSERT_EQ(points.size(), 4u * 18u);
  for (int k = 0; k < 18; ++k) {
    const double r0 = points[k].relative_error_commanded;
    const double d20 = points[18 + k].relative_error_commanded - r0;
    const double d40 = points[36 + k].relative_error_commanded - r0;
    const double d60 = points[54 + k].relative_error_commanded - r0;
    // Linear in Δ to first order: second-order terms are O(Δ) ≈ 3e-4 relative of the change.
    EXPECT_NEAR(d40, 2 * d20, 1e-2 * std::abs(d20) + 1e-12) << k;
    EXPECT_NEAR(d60, 3 * d20, 1e-2 * std::abs(d20) + 1e-12) << k;
    // The linear method's floor: its second-order terms ½|Mx̄ + b|² are themselves linear and
    // quadratic in x̄, so they shift the estimate by a fixed amount whatever the attitudes;
    // with encoder angles nothing else changes with Δ.
    for (int i = 1; i < 4; ++i)
      EXPECT_NEAR(points[18 * i + k].relative_error_encoder, points[k].relative_error_encoder, 1e-7)
          << k;
    EXPECT_DOUBLE_EQ(points[k].relative_error_commanded, points[k].relative_error_encoder);
  }
  // And the commanded error at 60" is well above the floor's change for at least one parameter.
  double worst = 0;
  for (int k = 0; k < 18; ++k)
    worst = std::max(worst, std::abs(points[54 + k].relative_error_commanded -
                                     points[k].relative_error_commanded));
  EXPECT_GT(worst, 1e-4);
}

TEST(Sensitivity, CommandLineWritesTheSpecCsvAndAnSvg) {
  const std::string bin = std::string(CALSTAND_BINARY_DIR);
  const std::string csv = bin + "/tests/plans/sensitivity.csv";
  const std::string svg = bin + "/tests/plans/sensitivity.svg";
  std::remove(svg.c_str());
  const std::string cmd = bin + "/tools/standcal sensitivity --plan " + kSrc +
                          "/plans/demo.toml --config " + kSrc +
                          "/config/standd.example.toml --max-arcsec 30 --step-arcsec 10 "
                          "--axis inner --csv " +
                          csv + " --svg " + svg;
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  std::ifstream in(csv);
  std::string header;
  std::getline(in, header);
  EXPECT_EQ(header, "delta_arcsec,triad,parameter,relative_error_commanded,relative_error_encoder");
  int rows = 0;
  std::string line, last;
  while (std::getline(in, line)) ++rows, last = line;
  EXPECT_EQ(rows, 4 * 18);  // Δ = 0, 10, 20, 30; 9 parameters of 2 triads
  EXPECT_EQ(last.rfind("30,gyroscope,nonorthogonality.yz,", 0), 0u) << last;
  std::stringstream svg_text;
  svg_text << std::ifstream(svg).rdbuf();
  EXPECT_NE(svg_text.str().find("<svg"), std::string::npos);
  EXPECT_NE(svg_text.str().find("nonorthogonality.xz"), std::string::npos);

  const std::string bad_axis = bin + "/tools/standcal sensitivity --plan " + kSrc +
                               "/plans/demo.toml --config " + kSrc +
                               "/config/standd.example.toml --axis middle > /dev/null 2>&1";
  EXPECT_EQ(WEXITSTATUS(std::system(bad_axis.c_str())), 2);
}

TEST(Sensitivity, TruthFileInResultJsonKeys) {
  const std::string bin = std::string(CALSTAND_BINARY_DIR);
  const std::string dir = bin + "/tests/plans";
  // Larger errors than the paper's: the linear method's floor grows with them (second order).
  std::ofstream(dir + "/truth.json") << R"({"accelerometer": {"bias": [0.05, -0.03, 0.02],
      "scale_error": [0.01, -0.005, 0.002], "nonorthogonality": {"xy": 0.004, "xz": -0.002, "yz": 0.003}},
      "gyroscope": {"bias": [0.01, 0.02, -0.01],
      "misalignment": [[0.01, 0.001, 0.002], [0.003, -0.01, 0.001], [-0.001, 0.004, 0.005]]}})";  // p_xz = 0.001: every pair non-zero
  const std::string base = bin + "/tools/standcal sensitivity --plan " + kSrc +
                           "/plans/demo.toml --config " + kSrc +
                           "/config/standd.example.toml --max-arcsec 0 --step-arcsec 1 ";
  FILE* p = popen((base + "--truth " + dir + "/truth.json").c_str(), "r");
  ASSERT_NE(p, nullptr);
  char line[512];
  int rows = 0;
  double worst_acc = 0;
  while (std::fgets(line, sizeof line, p)) {
    double delta, rc, re;
    char triad[32], param[64];
    if (std::sscanf(line, "%lf,%31[^,],%63[^,],%lf,%lf", &delta, triad, param, &rc, &re) != 5)
      continue;
    ++rows;
    EXPECT_DOUBLE_EQ(rc, re) << line;  // Δ = 0: commanded and encoder angles coincide
    if (std::string(triad) == "accelerometer") worst_acc = std::max(worst_acc, std::abs(re));
  }
  EXPECT_EQ(pclose(p), 0);
  EXPECT_EQ(rows, 18);
  // Percent-level errors give a linear-method floor far above the paper-size case's 6e-4.
  EXPECT_GT(worst_acc, 1e-3);

  std::ofstream(dir + "/bad_truth.json") << R"({"gyroscope": {"bias": [1, 2]}})";
  FILE* b = popen((base + "--truth " + dir + "/bad_truth.json 2>&1").c_str(), "r");
  ASSERT_NE(b, nullptr);
  std::string out;
  while (std::fgets(line, sizeof line, b)) out += line;
  EXPECT_EQ(WEXITSTATUS(pclose(b)), 1);
  EXPECT_NE(out.find("bad_truth.json: gyroscope.bias: expected an array of 3 numbers"),
            std::string::npos)
      << out;
}
