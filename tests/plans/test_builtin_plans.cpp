// Every shipped plan parses, fits the reference stand and identifies what it promises
// (docs/plans.md): the 6-position plan is singular for exactly the three pairs, the 24-attitude
// plan is complete with condition number < 10, the rate plans show the perpendicular-axes
// rank-7 trap and its two remedies. Expected sigmas are checked against closed forms.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <set>

#include "config/load_config.hpp"
#include "config/make_stand_chain.hpp"
#include "config/read_text_file.hpp"
#include "planning/plan_observability.hpp"
#include "planning/validate_plan.hpp"
#include "tests/plans/example_stand.hpp"

namespace fs = std::filesystem;
using namespace calstand;

namespace {

using planning_test::example_stand;
using planning_test::kSrc;

// The same stand with perpendicular axes: the inner axis along the outer carriage's z.
config::StandConfig perpendicular_stand() {
  auto s = example_stand();
  s.table.axes[1].axis = Eigen::Vector3d::UnitZ();
  return s;
}

plans::Plan builtin(const std::string& name) {
  const std::string path = kSrc + "/plans/" + name + ".toml";
  return plans::parse_plan(config::read_text_file(path), path);
}

plans::PlanCheck check(const std::string& name, const config::StandConfig& stand) {
  return plans::check_plan(builtin(name), config::make_stand_chain(stand), stand.site,
                           plans::NoiseDensities{});
}

struct ToolRun {
  int rc;
  std::string out;
};

ToolRun standcal(const std::string& args) {
  const std::string cmd = std::string(CALSTAND_BINARY_DIR) + "/tools/standcal " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  ToolRun r{-1, ""};
  if (!p) return r;
  char buf[4096];
  while (size_t n = fread(buf, 1, sizeof buf, p)) r.out.append(buf, n);
  const int status = pclose(p);
  r.rc = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

}  // namespace

TEST(BuiltinPlans, EveryShippedPlanParsesAndFitsTheExampleStand) {
  const auto stand = example_stand();
  int count = 0;
  for (const auto& entry : fs::directory_iterator(kSrc + "/plans")) {
    if (entry.path().extension() != ".toml") continue;
    SCOPED_TRACE(entry.path().string());
    const auto plan = plans::parse_plan(config::read_text_file(entry.path()), entry.path());
    EXPECT_EQ(plan.name, entry.path().stem().string());  // a plan is found by its file name
    EXPECT_FALSE(plan.description.empty());
    for (const auto& e : plans::validate_plan_against_stand(plan, stand)) ADD_FAILURE() << e.what();
    ++count;
  }
  EXPECT_GE(count, 4);
}

TEST(BuiltinPlans, SixPositionIsSingularForExactlyThePairs) {
  const auto c = check("six-position", example_stand());
  EXPECT_EQ(c.accelerometer.rows, 6);
  EXPECT_EQ(c.accelerometer.report.rank, 6);
  EXPECT_EQ(
      std::set<std::string>(c.accelerometer.report.unobservable.begin(),
                            c.accelerometer.report.unobservable.end()),
      (std::set<std::string>{"nonorthogonality.xy", "nonorthogonality.xz", "nonorthogonality.yz"}));
  EXPECT_FALSE(c.ok());
  // Closed form for ± pairs of each axis with white noise σ = density/√dwell on each mean:
  // B_j = (y⁺ − y⁻)/2 → σ/√2; e_j = (y⁺ + y⁻ − 2g)/(2g)-ish → σ/(g√2).
  const double sigma = plans::NoiseDensities{}.acc_mps2_per_rthz / std::sqrt(20.0);
  const double g = calibration::site_gravity_mps2(example_stand().site);
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(c.accelerometer.sigma(k), sigma / std::sqrt(2.0), 1e-6 * sigma);
    EXPECT_NEAR(c.accelerometer.sigma(3 + k), sigma / (g * std::sqrt(2.0)), 1e-6 * sigma / g);
  }
}

TEST(BuiltinPlans, TwentyFourAttitudesIdentifyTheAccelerometerWellConditioned) {
  const auto c = check("two-axis-24", example_stand());
  EXPECT_EQ(c.accelerometer.rows, 24);
  EXPECT_EQ(c.accelerometer.report.rank, 9);
  EXPECT_LT(c.accelerometer.report.condition_number, 10.0);
  EXPECT_TRUE(c.accelerometer.report.unobservable.empty());
  EXPECT_TRUE(c.ok());
  EXPECT_FALSE(c.calibrate_gyroscope);  // it promises the accelerometer only
}

TEST(BuiltinPlans, DemoIdentifiesBothTriadsOnTheExampleStand) {
  const auto c = check("demo", example_stand());
  EXPECT_EQ(c.accelerometer.report.rank, 9);
  EXPECT_EQ(c.gyroscope.report.rank, 9);
  EXPECT_TRUE(c.ok());
  // The same plan on a perpendicular table falls into the trap for the gyroscope.
  EXPECT_EQ(check("demo", perpendicular_stand()).gyroscope.report.rank, 7);
}

// The docs' examples run this plan: it must stay complete for the accelerometer, and its
// settle/dwell short (the examples' test runs it twice).
TEST(BuiltinPlans, QuickIdentifiesTheAccelerometerOnTheExampleStand) {
  const auto c = check("quick", example_stand());
  EXPECT_EQ(c.accelerometer.rows, 12);
  EXPECT_EQ(c.accelerometer.report.rank, 9);
  EXPECT_LT(c.accelerometer.report.condition_number, 10.0);
  EXPECT_FALSE(c.calibrate_gyroscope);
  EXPECT_TRUE(c.ok());
}

TEST(BuiltinPlans, RatePlanShowsThePerpendicularAxesTrapAndItsRemedies) {
  const auto skewed = check("rate-two-axis", example_stand());
  EXPECT_EQ(skewed.gyroscope.report.rank, 9);
  EXPECT_LT(skewed.gyroscope.report.condition_number, 10.0);
  EXPECT_TRUE(skewed.ok());

  const auto perpendicular = check("rate-two-axis", perpendicular_stand());
  EXPECT_EQ(perpendicular.gyroscope.report.rank, 7);
  EXPECT_FALSE(perpendicular.ok());
  // Inner axis along body z: the pairs coupling z to the x-y great circle are out.
  EXPECT_EQ(std::set<std::string>(perpendicular.gyroscope.report.unobservable.begin(),
                                  perpendicular.gyroscope.report.unobservable.end()),
            (std::set<std::string>{"nonorthogonality.xz", "nonorthogonality.yz"}));

  const auto remount = check("rate-two-axis-remount", perpendicular_stand());
  EXPECT_EQ(remount.gyroscope.report.rank, 9);
  EXPECT_TRUE(remount.ok());
}

TEST(BuiltinPlans, PerpendicularTrapHoldsWhateverTheMount) {
  // docs/plans.md: "rank 7, whatever the mount". A general mount mixes the null directions into
  // combinations of scale errors and pairs; there are still two.
  auto stand = perpendicular_stand();
  stand.stand.mount = {23.0, -41.0, 67.0};
  const auto c = check("rate-two-axis", stand);
  EXPECT_EQ(c.gyroscope.report.rank, 7);
  EXPECT_EQ(c.gyroscope.report.unobservable.size(), 2u);
  for (const auto& u : c.gyroscope.report.unobservable)
    EXPECT_EQ(u.find("bias"), std::string::npos) << u;
}

TEST(BuiltinPlans, PlanCheckExitCodesAndNames) {
  const std::string cfg = " --config " + kSrc + "/config/standd.example.toml";
  const ToolRun six = standcal("plan-check " + kSrc + "/plans/six-position.toml" + cfg);
  EXPECT_EQ(six.rc, 3) << six.out;
  for (const char* pair : {"nonorthogonality.xy", "nonorthogonality.xz", "nonorthogonality.yz"})
    EXPECT_NE(six.out.find(std::string("unobservable: ") + pair), std::string::npos) << six.out;

  const ToolRun t24 = standcal("plan-check " + kSrc + "/plans/two-axis-24.toml" + cfg + " --json");
  EXPECT_EQ(t24.rc, 0) << t24.out;
  EXPECT_NE(t24.out.find("\"rank\": 9"), std::string::npos) << t24.out;

  // A plan that does not fit the stand: exit 1, the located problem on stderr.
  const std::string bad = std::string(CALSTAND_BINARY_DIR) + "/tests/plans/bad_plan.toml";
  std::FILE* f = std::fopen(bad.c_str(), "w");
  ASSERT_NE(f, nullptr);
  std::fputs("name = \"bad\"\n[[step]]\nangles_deg = {outer = 0, middle = 3}\n", f);
  std::fclose(f);
  const ToolRun b = standcal("plan-check " + bad + cfg);
  EXPECT_EQ(b.rc, 1);
  EXPECT_NE(b.out.find("bad_plan.toml:2: step[1].angles_deg.middle: the stand has no axis"),
            std::string::npos)
      << b.out;
}
