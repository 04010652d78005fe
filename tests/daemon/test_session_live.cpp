// The live estimate of a running session (issue 7 item 5): the accelerometer Kalman filter
// after every finished step in GET /v1/sessions/{id} and each SSE `step` event; the plan's
// [stop_early] ending a session once its targets are met (both triads, order-aware: issue 14);
// dwell_target shortening the dwells; record = "allan" noise recordings kept as
// samples/NNN.npy, left out of the solve, served by GET …/samples/{n}.npy.
// Against the in-process fakes of rig.hpp (200 Hz, noise 3e-3 m/s² per sample).

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "api/server/router.hpp"
#include "calibration/triad_estimate.hpp"
#include "formats/npy.hpp"
#include "formats/positions_csv.hpp"
#include "rig.hpp"
#include "tools/standctl/progress.hpp"

namespace calstand::daemon::testing {
namespace {

namespace fs = std::filesystem;

// θ in kParameterNames order from a result.json triad block.
std::array<double, 9> values(const nlohmann::json& t) {
  return {t["bias"][0],
          t["bias"][1],
          t["bias"][2],
          t["scale_error"][0],
          t["scale_error"][1],
          t["scale_error"][2],
          t["nonorthogonality"]["xy"],
          t["nonorthogonality"]["xz"],
          t["nonorthogonality"]["yz"]};
}

std::array<double, 9> truth_of(const drivers::FakeTriadTruth& t) {
  return {t.B[0],    t.B[1],        t.B[2],        t.M(0, 0),    t.M(1, 1),
          t.M(2, 2), 2 * t.M(0, 1), 2 * t.M(0, 2), 2 * t.M(1, 2)};
}

struct StepEvents {
  std::vector<nlohmann::json> live;  // the `live` of every `step` event, in order
  std::shared_ptr<void> handle;
};

StepEvents follow(Rig& rig, const std::string& id) {
  StepEvents ev;
  ApiReply err;
  auto* out = &ev.live;
  ev.handle = rig.backend_->subscribe_events(
      id, std::nullopt,
      [out](std::uint64_t, const std::string& e, const nlohmann::json& d) {
        if (e == "step") out->push_back(d.value("live", nlohmann::json()));
        return true;
      },
      err);
  EXPECT_TRUE(ev.handle);
  return ev;
}

TEST(SessionEngineLive, EstimateConvergesAndAgreesWithTheBatchResult) {
  Rig rig;
  // No [imu.noise]: the filter weighs each step by its own scatter, as the batch solver does
  // (the example config's 6e-4 m/s²/√Hz is 2.9× the fake's 3e-3/√200 Hz = 2.1e-4).
  rig.cfg_.imu.noise.reset();
  rig.write_plan("static12", static_plan("static12", 0.3));
  const std::string id = rig.create({{"plan", "static12"}});
  auto ev = follow(rig, id);
  const auto j = rig.run_to_end(id);
  rig.io_.run_for(std::chrono::milliseconds(50));
  ASSERT_EQ(j["state"], "done") << j.dump();
  ASSERT_EQ(ev.live.size(), 12u);
  // Every step event carries the live estimate with the filter's step count.
  for (size_t k = 0; k < ev.live.size(); ++k) {
    ASSERT_TRUE(ev.live[k].is_object()) << k;
    EXPECT_EQ(ev.live[k]["steps"], static_cast<int>(k + 1));
  }
  ASSERT_TRUE(j.contains("live"));
  EXPECT_EQ(j["live"]["steps"], 12);
  // The trace (docs/noise-and-ekf.md quotes it): the largest sigma of each group per step.
  for (size_t k = 0; k < ev.live.size(); ++k) {
    const auto sg = values(ev.live[k]["accelerometer"]["sigma"]);
    std::printf("live step %2zu rank %d  max sigma bias %.3g  scale %.3g  pair %.3g\n", k + 1,
                ev.live[k]["accelerometer"]["rank"].get<int>(), std::max({sg[0], sg[1], sg[2]}),
                std::max({sg[3], sg[4], sg[5]}), std::max({sg[6], sg[7], sg[8]}));
  }
  // Convergence: the sigma of every parameter does not grow from step to step (information
  // only adds), and fell by far from the prior (1 m/s², 0.1) once rank 9 is reached.
  for (size_t k = 1; k < ev.live.size(); ++k) {
    const auto a = values(ev.live[k - 1]["accelerometer"]["sigma"]);
    const auto b = values(ev.live[k]["accelerometer"]["sigma"]);
    for (int i = 0; i < 9; ++i) EXPECT_LE(b[i], a[i] * (1 + 1e-6)) << k << " " << i;
  }
  const auto& live = j["live"]["accelerometer"];
  EXPECT_EQ(live["rank"], 9);
  const auto ls = values(live["sigma"]);
  for (int i = 0; i < 3; ++i) EXPECT_LT(ls[i], 1e-2);
  for (int i = 3; i < 9; ++i) EXPECT_LT(ls[i], 1e-3);

  // Agreement with the batch (nonlinear, encoder) result of result.json: the same rows, the
  // same per-step noise (sample scatter / n); the relinearised filter ends on the batch
  // solution to a small fraction of σ (docs/noise-and-ekf.md), so 1σ of the filter is a
  // margin, and the two sigmas agree within 30 % (the filter's prior and the batch's
  // residual scaling differ a little).
  const auto result = nlohmann::json::parse(read_text(rig.session_path(id) + "/result.json"));
  const auto batch = values(result["accelerometer"]);
  const auto bs = values(result["accelerometer"]["sigma"]);
  const auto lv = values(live);
  const auto truth = truth_of(default_truth().acc);
  for (int i = 0; i < 9; ++i) {
    EXPECT_LE(std::abs(lv[i] - batch[i]), ls[i]) << calibration::kParameterNames[i];
    EXPECT_LE(std::abs(lv[i] - truth[i]), 4 * ls[i]) << calibration::kParameterNames[i];
    EXPECT_NEAR(ls[i] / bs[i], 1.0, 0.3) << calibration::kParameterNames[i];
  }
  ASSERT_TRUE(result.contains("live"));
  EXPECT_EQ(result["live"]["steps"], 12);
  // standctl's view of it: one summary line, nine table rows.
  const std::string line = standctl::live_summary(j["live"]);
  EXPECT_EQ(line.rfind("live: 12 steps, σ bias ≤ ", 0), 0u) << line;
  EXPECT_EQ(standctl::live_rows(j["live"]).size(), 9u);
  EXPECT_FALSE(result.contains("stopped_early"));
}

// Targets the filter meets after 11 of the 12 steps of static12 at 0.3 s dwell with the example
// config's [imu.noise] (6e-4 m/s²/√Hz, which dominates the fake's scatter, so the sigmas follow
// from geometry and dwell alone). Largest sigma (bias, scale, pair) measured after step
// 9: 1.8e-3 2.2e-4 4.0e-4; 10: 1.6e-3 1.9e-4 2.3e-4; 11: 9.0e-4 1.5e-4 2.0e-4;
// 12: 6.0e-4 9.5e-5 1.95e-4. The test checks the stop against the trace of targets_met, not a
// fixed step.
const char* kEarlyTargets =
    "[stop_early]\naccelerometer = {bias = 1.2e-3, scale_error = 1.7e-4, nonorthogonality = "
    "2.2e-4}";

TEST(SessionEngineLive, StopEarlyEndsTheSessionOnceEverySigmaIsBelowItsTarget) {
  Rig rig;
  rig.write_plan("early", static_plan("early", 0.3, kEarlyTargets));
  const std::string id = rig.create({{"plan", "early"}});
  auto ev = follow(rig, id);
  const auto j = rig.run_to_end(id);
  rig.io_.run_for(std::chrono::milliseconds(50));
  ASSERT_EQ(j["state"], "done") << j.dump();
  const int taken = j["step"];
  EXPECT_EQ(j["steps"], 12);
  EXPECT_GE(taken, 9);  // rank 9 needs nine attitudes
  EXPECT_LT(taken, 12);
  ASSERT_TRUE(j.contains("stopped_early")) << j.dump();
  EXPECT_EQ(j["stopped_early"]["after_steps"], taken);
  // Not before: targets_met was false after every step but the last one taken.
  ASSERT_EQ(static_cast<int>(ev.live.size()), taken);
  for (int k = 0; k < taken; ++k)
    EXPECT_EQ(ev.live[static_cast<size_t>(k)]["targets_met"], k == taken - 1) << k;
  const auto& last = ev.live.back();
  const auto s = values(last["accelerometer"]["sigma"]);
  for (int i = 0; i < 3; ++i) EXPECT_LT(s[i], last["targets"]["bias"].get<double>());
  for (int i = 3; i < 6; ++i) EXPECT_LT(s[i], last["targets"]["scale_error"].get<double>());
  for (int i = 6; i < 9; ++i) EXPECT_LT(s[i], last["targets"]["nonorthogonality"].get<double>());

  const std::string line = standctl::live_summary(last);
  EXPECT_NE(line.find("worst σ "), std::string::npos) << line;
  EXPECT_NE(line.find("targets met"), std::string::npos) << line;
  const auto rows = standctl::live_rows(last);
  ASSERT_EQ(rows.size(), 9u);
  for (const auto& r : rows) EXPECT_NE(r[3].find(" ok"), std::string::npos) << r[0];

  const std::string dir = rig.session_path(id);
  const auto record = nlohmann::json::parse(read_text(dir + "/record.json"));
  EXPECT_EQ(record["steps_done"], taken);
  EXPECT_EQ(record["steps"], 12);
  EXPECT_EQ(record["stopped_early"]["steps_skipped"], 12 - taken);
  const auto result = nlohmann::json::parse(read_text(dir + "/result.json"));
  EXPECT_EQ(result["stopped_early"]["after_steps"], taken);
  EXPECT_EQ(result["accelerometer"]["rows"], taken);  // the batch solve ran on the steps taken
  EXPECT_FALSE(fs::exists(dir + "/samples/" + std::string(taken < 10 ? "00" : "0") +
                          std::to_string(taken) + ".npy"));
}

// 12 static attitudes, then the 12 rate steps of plans/demo.toml (outer axis at 5 inner angles
// both ways, the inner axis both ways) twice over, at 360 °/s for one revolution.
std::string static_and_rate_plan() {
  std::string p = static_plan("both", 0.3);
  p.replace(p.find("calibrate = [\"accelerometer\"]"), 29,
            "calibrate = [\"accelerometer\", \"gyroscope\"]");
  for (int pass = 0; pass < 2; ++pass) {
    for (double inner : {0.0, 72.0, 144.0, -144.0, -72.0})
      for (double rate : {360.0, -360.0})
        p += "[[step]]\nangles_deg = {inner = " + std::to_string(inner) +
             "}\nrate_dps = {outer = " + std::to_string(rate) + "}\nrevolutions = 1\n";
    for (double rate : {360.0, -360.0})
      p += "[[step]]\nangles_deg = {outer = 0.0}\nrate_dps = {inner = " + std::to_string(rate) +
           "}\nrevolutions = 1\n";
  }
  return p;
}

// The live gyroscope estimate (issue 12): the rate steps so far re-solved after each one, shown
// from rank 9 on; honest about its sigma: within 3σ of the fake's truth, its sigma after half
// the rate steps within a factor 2 of the final solve's (√2 expected), and the last one the
// final solve itself. And `calibrate --wait`'s live lines: each only when it changed.
TEST(SessionEngineLive, GyroscopeEstimateAfterTheRateStepsIsHonestAboutItsSigma) {
  Rig rig;
  rig.write_plan("both", static_and_rate_plan());
  const std::string id = rig.create({{"plan", "both"}});
  auto ev = follow(rig, id);
  const auto j = rig.run_to_end(id, 300.0);
  rig.io_.run_for(std::chrono::milliseconds(50));
  ASSERT_EQ(j["state"], "done") << j.dump();
  ASSERT_EQ(ev.live.size(), 36u);
  // None before the rate steps; once shown it stays, with the count of rate steps.
  int first = -1;
  for (size_t k = 0; k < ev.live.size(); ++k) {
    const bool has = ev.live[k].contains("gyroscope");
    if (k < 12) {
      EXPECT_FALSE(has) << k;
    }
    if (has && first < 0) first = static_cast<int>(k);
    if (first >= 0 && static_cast<int>(k) >= first) {
      ASSERT_TRUE(has) << k;
      EXPECT_EQ(ev.live[k]["gyroscope_steps"], static_cast<int>(k) - 11) << k;
      EXPECT_EQ(ev.live[k]["gyroscope"]["rank"], 9) << k;
    }
  }
  ASSERT_GE(first, 12);
  ASSERT_LE(first, 23);  // rank 9 by the end of the first pass
  const auto result = nlohmann::json::parse(read_text(rig.session_path(id) + "/result.json"));
  const auto final_sigma = values(result["gyroscope"]["sigma"]);
  const auto truth = truth_of(default_truth().gyro);
  const nlohmann::json& half = ev.live[23]["gyroscope"];  // after the first 12 rate steps
  const nlohmann::json& last = ev.live[35]["gyroscope"];
  const auto hv = values(half), hs = values(half["sigma"]);
  const auto lv = values(last), ls = values(last["sigma"]);
  const auto rv = values(result["gyroscope"]);
  for (int i = 0; i < 9; ++i) {
    const char* name = calibration::kParameterNames[i];
    EXPECT_GT(hs[i], 0.0) << name;
    EXPECT_LE(std::abs(hv[i] - truth[i]), 3 * hs[i]) << name;
    EXPECT_LE(std::abs(lv[i] - truth[i]), 3 * ls[i]) << name;
    EXPECT_GT(hs[i] / final_sigma[i], 0.5) << name;
    EXPECT_LT(hs[i] / final_sigma[i], 2.0) << name;
    EXPECT_NEAR(lv[i], rv[i], 1e-9 * std::max(1.0, std::abs(rv[i]))) << name;
    EXPECT_NEAR(ls[i], final_sigma[i], 1e-9 * final_sigma[i]) << name;
  }
  EXPECT_EQ(result["live"]["gyroscope_steps"], 24);

  // The rate steps change only the gyroscope line: the accelerometer's is printed once per
  // static step, never repeated after a rate step.
  standctl::LiveLinePrinter printer;
  int acc_lines = 0, gyro_lines = 0;
  for (const auto& live : ev.live) {
    const std::string printed = printer.changed(live);
    for (size_t at = 0; at < printed.size();) {
      const size_t end = std::min(printed.find('\n', at), printed.size());
      const std::string line = printed.substr(at, end - at);
      (line.rfind("live gyroscope:", 0) == 0 ? gyro_lines : acc_lines)++;
      at = end + 1;
    }
  }
  EXPECT_EQ(acc_lines, 12);
  EXPECT_EQ(gyro_lines, 36 - first);
}

// The largest sigma of each group (bias, scale_error, nonorthogonality) of a live triad.
std::array<double, 3> group_max(const nlohmann::json& triad) {
  const auto s = values(triad["sigma"]);
  return {std::max({s[0], s[1], s[2]}), std::max({s[3], s[4], s[5]}), std::max({s[6], s[7], s[8]})};
}

// The plan steps that left a row in positions.csv.
std::vector<int> rows_taken(const std::string& dir) {
  std::vector<int> out;
  for (const auto& p : formats::parse_positions_csv(read_text(dir + "/positions.csv"), "p.csv"))
    out.push_back(p.index);
  return out;
}

// Both triads with targets (issue 14): the static steps stop once the accelerometer meets its
// targets, the rate steps still run until the gyroscope meets its own, then the session ends.
// The gyroscope's largest sigmas (bias, scale, pair) of this plan after each rate step from
// rank 9 on, measured: 11 rate steps 1.38e-5 3.9e-6 4.9e-6; 12: 1.03e-5 2.6e-6 4.6e-6; 24:
// 7.6e-6 1.8e-6 3.3e-6. As above, the stop is checked against the trace, not a fixed step.
TEST(SessionEngineLive, StopEarlyForBothTriadsRunsEachTriadsStepsUntilItsTargetsAreMet) {
  Rig rig;
  std::string plan = static_and_rate_plan();
  plan.replace(plan.find("\n[[step]]"), 1,
               "\n" + std::string(kEarlyTargets) +
                   "\ngyroscope = {bias = 1.2e-5, scale_error = 3.2e-6, "
                   "nonorthogonality = 5.5e-6}\n");
  rig.write_plan("both", plan);
  const std::string id = rig.create({{"plan", "both"}});
  auto ev = follow(rig, id);
  const auto j = rig.run_to_end(id, 300.0);
  rig.io_.run_for(std::chrono::milliseconds(50));
  ASSERT_EQ(j["state"], "done") << j.dump();
  const std::string dir = rig.session_path(id);
  const std::vector<int> taken = rows_taken(dir);
  ASSERT_EQ(ev.live.size(), taken.size());
  // The accelerometer met its targets after static step k_acc, the gyroscope after the last
  // step taken: targets_met flips once and stays, gyroscope_targets_met only at the end.
  size_t k_acc = ev.live.size();
  for (size_t k = 0; k < ev.live.size(); ++k) {
    if (ev.live[k].value("targets_met", false) && k_acc == ev.live.size()) k_acc = k;
    EXPECT_EQ(ev.live[k].value("targets_met", false), k >= k_acc) << k;
    EXPECT_EQ(ev.live[k].value("gyroscope_targets_met", false), k + 1 == ev.live.size()) << k;
  }
  ASSERT_LT(k_acc, 12u) << "the accelerometer's targets were met within the static steps";
  // Rows: the static steps up to k_acc, then rate steps from 12 on without a gap, and fewer
  // than all 24 of them.
  for (size_t k = 0; k <= k_acc; ++k) EXPECT_EQ(taken[k], static_cast<int>(k));
  ASSERT_GT(taken.size(), k_acc + 1);
  for (size_t k = k_acc + 1; k < taken.size(); ++k)
    EXPECT_EQ(taken[k], 12 + static_cast<int>(k - k_acc - 1)) << k;
  EXPECT_LT(taken.back(), 35);
  EXPECT_GE(taken.back(), 22);  // rank 9 needs 11 rate steps here

  ASSERT_TRUE(j.contains("stopped_early")) << j.dump();
  const auto result = nlohmann::json::parse(read_text(dir + "/result.json"));
  const auto& early = result["stopped_early"];
  EXPECT_EQ(early["after_steps"], static_cast<int>(taken.size()));
  EXPECT_EQ(early["steps_skipped"], 36 - static_cast<int>(taken.size()));
  EXPECT_EQ(early["skipped"].size(), 36 - taken.size());
  EXPECT_EQ(early["skipped"][0], static_cast<int>(k_acc) + 1);
  EXPECT_NE(early["reason"].get<std::string>().find("accelerometer and gyroscope"),
            std::string::npos)
      << early.dump();
  EXPECT_DOUBLE_EQ(early["gyroscope_targets"]["bias"], 1.2e-5);
  // The result meets the targets: the gyroscope's final solve is the last live re-solve; the
  // accelerometer's batch sigma (the fake's scatter) is below the filter's ([imu.noise]).
  const auto g = group_max(result["gyroscope"]);
  EXPECT_LT(g[0], 1.2e-5);
  EXPECT_LT(g[1], 3.2e-6);
  EXPECT_LT(g[2], 5.5e-6);
  const auto a = group_max(result["accelerometer"]);
  EXPECT_LT(a[0], 1.2e-3);
  EXPECT_LT(a[1], 1.7e-4);
  EXPECT_LT(a[2], 2.2e-4);
  const auto record = nlohmann::json::parse(read_text(dir + "/record.json"));
  EXPECT_EQ(record["steps_done"], static_cast<int>(taken.size()));
  EXPECT_EQ(record["stopped_early"]["steps_skipped"], 36 - static_cast<int>(taken.size()));
  // standctl: the gyroscope's line names its worst sigma against its target.
  const std::string line = standctl::live_summary(ev.live.back());
  EXPECT_NE(line.find("live gyroscope: "), std::string::npos) << line;
  EXPECT_NE(line.find("targets met"), std::string::npos) << line;
  size_t ok_rows = 0;
  for (const auto& r : standctl::live_rows(ev.live.back()))
    ok_rows += r[0].rfind("gyroscope.", 0) == 0 && r[3].find(" ok") != std::string::npos;
  EXPECT_EQ(ok_rows, 9u);
}

// Adaptive dwell (issue 14): without [imu.noise] the step's own scatter decides. The fake's
// 3e-3 m/s² per sample at 200 Hz reaches 3e-4 after 100 samples, so the 200-sample minimum
// (1 s) ends each step, well before its dwell_s of 2.5 s.
TEST(SessionEngineLive, AdaptiveDwellEndsAStepOnceItsMeanReachesTheTarget) {
  Rig rig({}, {}, default_truth(), {}, [](config::StandConfig& c) { c.imu.noise.reset(); });
  rig.write_plan("adaptive",
                 static_plan("adaptive", 2.5, "dwell_target = {acc_mps2 = 3e-4, min_s = 0.5}"));
  const std::string id = rig.create({{"plan", "adaptive"}});
  const auto j = rig.run_to_end(id, 120.0);
  ASSERT_EQ(j["state"], "done") << j.dump();
  const auto rows = formats::parse_positions_csv(read_text(rig.session_path(id) + "/positions.csv"),
                                                 "positions.csv");
  ASSERT_EQ(rows.size(), 12u);
  for (const auto& p : rows) {
    const double dwell = p.t_end_s - p.t_start_s;
    EXPECT_LT(dwell, 2.0) << p.index;  // shortened
    EXPECT_GE(dwell, 0.5) << p.index;  // min_s
    EXPECT_GE(p.samples, calstand::plans::kMinDwellSamples) << p.index;
    // The row states the dwell it took: its scatter over its sample count meets the target.
    ASSERT_TRUE(p.acc_std_mps2);
    EXPECT_LE(p.acc_std_mps2->maxCoeff() / std::sqrt(p.samples), 3e-4) << p.index;
  }
  const auto result = nlohmann::json::parse(read_text(rig.session_path(id) + "/result.json"));
  const auto truth = truth_of(default_truth().acc);
  const auto v = values(result["accelerometer"]), s = values(result["accelerometer"]["sigma"]);
  for (int i = 0; i < 9; ++i)
    EXPECT_LE(std::abs(v[i] - truth[i]), 4 * s[i]) << calibration::kParameterNames[i];
}

// Skipped steps leave no row, so a resumed session must continue after the last row's plan
// index, not at the row count (which would run a step again or one the rule skipped). Both
// triads, accelerometer targets only: a static step is skipped once they are met, every rate
// step runs (the gyroscope has no targets); SIGTERM during the rate steps, restart, resume.
TEST(SessionEngineLive, AResumedSessionContinuesAfterTheLastRowNotAtTheRowCount) {
  const std::string state_dir = Rig::make_temp_dir();
  std::string plan = static_and_rate_plan();
  plan.replace(plan.find("\n[[step]]"), 1, "\n" + std::string(kEarlyTargets) + "\n");
  std::string id;
  std::vector<int> before;
  {
    Rig rig({}, {}, default_truth(), state_dir);
    rig.write_plan("both", plan);
    id = rig.create({{"plan", "both"}});
    rig.run_until(
        id, [](const nlohmann::json& j) { return j["step"] >= 15; }, 200.0);
    rig.shutdown();
    ASSERT_EQ(rig.session(id)["state"], "interrupted");
    before = rows_taken(rig.session_path(id));
  }
  // The accelerometer met its targets before the 12th static step (as in the test above), so
  // a static step has no row: the next plan index is beyond the row count.
  ASSERT_GE(before.size(), 15u);
  ASSERT_GT(before.back() + 1, static_cast<int>(before.size())) << "no step was skipped";
  Rig rig({}, {}, default_truth(), state_dir);
  ASSERT_EQ(rig.backend_->session_action(id, "resume").status, 202);
  const auto j = rig.run_to_end(id, 300.0);
  ASSERT_EQ(j["state"], "done") << j.dump();
  const std::vector<int> after = rows_taken(rig.session_path(id));
  // Every rate step once (12..35), no index twice, the rows before the restart kept.
  ASSERT_GE(after.size(), before.size());
  EXPECT_TRUE(std::equal(before.begin(), before.end(), after.begin()));
  for (size_t k = 1; k < after.size(); ++k) EXPECT_LT(after[k - 1], after[k]) << k;
  EXPECT_EQ(std::count_if(after.begin(), after.end(), [](int i) { return i >= 12; }), 24);
  const auto result = nlohmann::json::parse(read_text(rig.session_path(id) + "/result.json"));
  EXPECT_EQ(result["stopped_early"]["steps_skipped"], 36 - static_cast<int>(after.size()));
}

// Admission refuses nonsense targets with the plan file's line, before anything moves; a
// target of a triad the plan does not calibrate, or a gyroscope target without rate steps, is
// nonsense too. The stand stays free for the next session.
TEST(SessionEngineLive, AdmissionRefusesNonsenseTargetsWithTheirLine) {
  Rig rig;
  const struct {
    std::string extra, where;
  } cases[] = {
      {"[stop_early]\naccelerometer = {bias = -1e-3}",
       "bad0.toml:6: stop_early.accelerometer.bias"},
      {"[stop_early]\ngyroscope = {bias = 1e-5}", "bad1.toml:6: stop_early.gyroscope"},
      {"dwell_target = {acc_mps2 = 0}", "bad2.toml:5: dwell_target.acc_mps2"},
      {"dwell_target = {gyro_radps = 1e-5}", "bad3.toml:5: dwell_target.gyro_radps"},
  };
  int n = 0;
  for (const auto& c : cases) {
    const std::string name = "bad" + std::to_string(n++);
    rig.write_plan(name, static_plan(name, 0.3, c.extra));
    const ApiReply r = rig.backend_->create_session({{"plan", name}});
    EXPECT_EQ(r.status, 400) << r.body;
    EXPECT_NE(r.body.find(c.where), std::string::npos) << r.body;
  }
  rig.write_plan("good", static_plan("good", 0.3, "dwell_target = {acc_mps2 = 1e-3, min_s = 0.1}"));
  const std::string id = rig.create({{"plan", "good"}});
  EXPECT_EQ(rig.run_to_end(id)["state"], "done");
}

TEST(SessionEngineLive, AllanRecordingIsKeptServedAndLeftOutOfTheSolve) {
  Rig rig;
  rig.write_plan("noise", static_plan("noise", 0.2, "",
                                      "[[step]]\nangles_deg = {outer = 0, inner = 0}\n"
                                      "record = \"allan\"\ndwell_s = 1.0\n"));
  const std::string id = rig.create({{"plan", "noise"}});
  const auto j = rig.run_to_end(id);
  ASSERT_EQ(j["state"], "done") << j.dump();
  EXPECT_EQ(j["step"], 13);
  EXPECT_EQ(j["live"]["steps"], 12);  // the recording is not in the filter
  const std::string dir = rig.session_path(id);
  const auto npy = formats::read_npy_f64_file(dir + "/samples/000.npy");
  EXPECT_EQ(npy.cols(), 7u);
  EXPECT_NEAR(static_cast<double>(npy.rows()), 200.0, 2.0);  // 200 Hz × 1 s ± the edges
  const auto result = nlohmann::json::parse(read_text(dir + "/result.json"));
  EXPECT_EQ(result["accelerometer"]["rows"], 12);

  http::Router router(*rig.backend_);
  const std::string base = "/v1/sessions/" + id + "/samples/";
  auto r = router.route({"GET", base + "0.npy", ""});
  EXPECT_EQ(r.reply.status, 200);
  EXPECT_EQ(r.reply.content_type, "application/octet-stream");
  EXPECT_EQ(r.reply.body, read_text(dir + "/samples/000.npy"));
  EXPECT_EQ(router.route({"GET", base + "012.npy", ""}).reply.status, 200);
  EXPECT_EQ(router.route({"GET", base + "13.npy", ""}).reply.status, 404);
  EXPECT_EQ(router.route({"GET", base + "x.npy", ""}).reply.status, 404);
  EXPECT_EQ(router.route({"GET", base + "1.csv", ""}).reply.status, 404);
  EXPECT_EQ(router.route({"POST", base + "1.npy", ""}).reply.status, 405);
  EXPECT_EQ(router.route({"GET", "/v1/sessions/nope/samples/0.npy", ""}).reply.status, 404);
}

}  // namespace
}  // namespace calstand::daemon::testing
