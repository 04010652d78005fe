// result.json keys (docs/formats.md): null for what is not estimated, the unidentifiable form.
#include <gtest/gtest.h>

#include "formats/result_json.hpp"

using namespace calstand::calibration;
using calstand::formats::to_json;
using calstand::formats::triad_to_json;

TEST(ResultJson, KeysValuesAndNulls) {
  CalibrationResult r;
  r.method = Method::linear;
  r.angles = AttitudeSource::commanded;
  r.latitude_deg = 50.45;
  r.gravity_mps2 = 9.81;
  TriadEstimate& a = r.accelerometer;
  for (int i = 0; i < 9; ++i) {
    a.theta(i) = 0.001 * (i + 1);
    a.sigma(i) = 1e-5 * (i + 1);
    a.estimated[i] = i < 6;
  }
  a.rank = 6;
  a.condition_number = 2.5;
  a.residual_rms = 1e-4;
  a.unobservable = {"nonorthogonality.xy", "nonorthogonality.xz", "nonorthogonality.yz"};
  a.compensation_matrix(0, 1) = 0.25;
  a.compensation_bias = Eigen::Vector3d(1, 2, 3);
  r.gyroscope.identifiable = false;
  r.gyroscope.reason = "no latitude";

  const auto j = to_json(r);
  EXPECT_EQ(j["method"], "linear");
  EXPECT_EQ(j["angles"], "commanded");
  EXPECT_DOUBLE_EQ(j["site"]["latitude_deg"].get<double>(), 50.45);
  EXPECT_DOUBLE_EQ(j["site"]["gravity_mps2"].get<double>(), 9.81);
  const auto& acc = j["accelerometer"];
  EXPECT_DOUBLE_EQ(acc["bias"][1].get<double>(), 0.002);
  EXPECT_DOUBLE_EQ(acc["scale_error"][2].get<double>(), 0.006);
  EXPECT_TRUE(acc["nonorthogonality"]["xy"].is_null());
  EXPECT_TRUE(acc["sigma"]["nonorthogonality"]["yz"].is_null());
  EXPECT_DOUBLE_EQ(acc["sigma"]["bias"][0].get<double>(), 1e-5);
  EXPECT_DOUBLE_EQ(acc["compensation"]["matrix"][0][1].get<double>(), 0.25);
  EXPECT_DOUBLE_EQ(acc["compensation"]["bias"][2].get<double>(), 3.0);
  EXPECT_EQ(acc["rank"], 6);
  EXPECT_DOUBLE_EQ(acc["condition_number"].get<double>(), 2.5);
  EXPECT_DOUBLE_EQ(acc["residual_rms"].get<double>(), 1e-4);
  EXPECT_EQ(acc["unobservable"].size(), 3u);
  EXPECT_FALSE(acc.contains("misalignment"));
  EXPECT_EQ(j["gyroscope"], (nlohmann::json{{"identifiable", false}, {"reason", "no latitude"}}));

  r.latitude_known = false;
  EXPECT_TRUE(to_json(r)["site"]["latitude_deg"].is_null());
}

TEST(ResultJson, VectorMethodCarriesMisalignment) {
  TriadEstimate t;
  t.estimated.fill(true);
  Eigen::Matrix3d M;
  M << 1, 2, 3, 4, 5, 6, 7, 8, 9;
  t.misalignment = M;
  const auto j = triad_to_json(t);
  ASSERT_TRUE(j.contains("misalignment"));
  EXPECT_EQ(j["misalignment"][1][2], 6.0);
  EXPECT_EQ(j["misalignment"][2][0], 7.0);
}
