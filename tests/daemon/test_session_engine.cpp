// The session engine (SessionRunner on the TableWorker thread, StanddBackend on the
// io_context) against in-process fakes: every step path, faults, abort, prompt/confirm,
// admission errors, crash recovery and resume. No sockets; the HTTP layer has its own tests.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <regex>
#include <stdexcept>
#include <string>

#include "calibration/reference.hpp"
#include "calibration/triad_estimate.hpp"
#include "formats/npy.hpp"
#include "formats/positions_csv.hpp"
#include "rig.hpp"

namespace calstand::daemon::testing {
namespace {

namespace fs = std::filesystem;

// The plan's `key = NUMBER` line set to value; a plan without one throws (the test fails)
// instead of running at the shipped pace.
void set_demo_plan_value(std::string& plan, const std::string& key, const std::string& value) {
  const std::regex line(key + " = [0-9.]+");
  if (!std::regex_search(plan, line))
    throw std::runtime_error("plans/demo.toml: no " + key + " line");
  plan = std::regex_replace(plan, line, key + " = " + value);
}

// plans/demo.toml as shipped, with settle/dwell shortened and the rate raised for the fake.
std::string demo_plan_fast() {
  std::string t = read_text(std::string(CALSTAND_SOURCE_DIR) + "/plans/demo.toml");
  set_demo_plan_value(t, "settle_s", "0.05");
  set_demo_plan_value(t, "dwell_s", "0.4");
  t = std::regex_replace(t, std::regex("= 120.0\\}"), "= 600.0}");
  t = std::regex_replace(t, std::regex("= -120.0\\}"), "= -600.0}");
  return t;
}

// |estimate − truth| ≤ 4σ for each of the 9 parameters; σ is the solver's own, from the
// residuals / per-step noise, so the check fails with ~6e-5 probability per parameter when
// the engine is right and reliably when rows, attitudes or rates are wrong.
void expect_within_4_sigma(const nlohmann::json& triad, const drivers::FakeTriadTruth& t,
                           const std::string& what) {
  ASSERT_TRUE(triad.contains("bias")) << what << ": " << triad.dump();
  const double truth[9] = {t.B[0],    t.B[1],        t.B[2],        t.M(0, 0),    t.M(1, 1),
                           t.M(2, 2), 2 * t.M(0, 1), 2 * t.M(0, 2), 2 * t.M(1, 2)};
  const auto& s = triad["sigma"];
  const double est[9] = {triad["bias"][0],
                         triad["bias"][1],
                         triad["bias"][2],
                         triad["scale_error"][0],
                         triad["scale_error"][1],
                         triad["scale_error"][2],
                         triad["nonorthogonality"]["xy"],
                         triad["nonorthogonality"]["xz"],
                         triad["nonorthogonality"]["yz"]};
  const double sig[9] = {s["bias"][0],
                         s["bias"][1],
                         s["bias"][2],
                         s["scale_error"][0],
                         s["scale_error"][1],
                         s["scale_error"][2],
                         s["nonorthogonality"]["xy"],
                         s["nonorthogonality"]["xz"],
                         s["nonorthogonality"]["yz"]};
  for (int i = 0; i < 9; ++i) {
    EXPECT_GT(sig[i], 0.0) << what << " " << calibration::kParameterNames[i];
    EXPECT_LE(std::abs(est[i] - truth[i]), 4 * sig[i])
        << what << " " << calibration::kParameterNames[i] << ": " << est[i] << " vs " << truth[i];
  }
}

TEST(SessionEngine, StaticPlanRunsToDoneAndWritesEveryFile) {
  Rig rig;
  rig.write_plan(
      "static12",
      static_plan(
          "static12", 0.3,
          "[limits]\naccelerometer = {bias = 0.1, scale_error = 0.01, nonorthogonality = 0.01}"));
  const std::string id = rig.create({{"plan", "static12"}, {"dut", "SN-1"}, {"label", "t"}});
  const auto j = rig.run_to_end(id);
  ASSERT_EQ(j["state"], "done") << j.dump();
  EXPECT_EQ(j["step"], 12);
  EXPECT_EQ(j["outcome"], "pass");

  const std::string dir = rig.session_path(id);
  for (const char* f : {"plan.toml", "positions.csv", "result.json", "record.json"})
    EXPECT_TRUE(fs::exists(dir + "/" + f)) << f;
  const auto positions = formats::parse_positions_csv(read_text(dir + "/positions.csv"), "p");
  ASSERT_EQ(positions.size(), 12u);
  for (int i = 0; i < 12; ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "/samples/%03d.npy", i);
    const auto npy = formats::read_npy_f64_file(dir + name);
    EXPECT_EQ(npy.cols(), 7u);
    EXPECT_EQ(static_cast<int>(npy.rows()), positions[i].samples);
    // 200 Hz for 0.3 s: 60 samples ± 1 at the edges.
    EXPECT_NEAR(static_cast<double>(npy.rows()), 60.0, 2.0);
  }
  // Encoder angles are the table's; the fake has no angle error, so they equal the commands
  // to the fake's integration step. The axes have slip rings: each target is the equivalent
  // nearest to where the axis stood (k·360° away from the plan's angle), and the inner
  // axis's single-turn encoder is unwrapped into that continuous angle.
  EXPECT_NEAR(std::remainder(positions[4].enc_deg.at("outer") - 90.0, 360.0), 0.0, 1e-6);
  EXPECT_NEAR(std::remainder(positions[4].enc_deg.at("inner") - 150.0, 360.0), 0.0, 1e-6);
  EXPECT_NEAR(positions[4].enc_deg.at("inner"), positions[4].cmd_deg.at("inner"), 1e-6);
  double inner_travel = 0.0;  // least motion: no step moves the inner axis more than 180°
  for (size_t i = 1; i < positions.size(); ++i) {
    const double d =
        std::abs(positions[i].enc_deg.at("inner") - positions[i - 1].enc_deg.at("inner"));
    EXPECT_LE(d, 180.0 + 1e-6) << i;
    inner_travel += d;
  }
  EXPECT_GT(inner_travel, 0.0);

  const auto result = nlohmann::json::parse(read_text(dir + "/result.json"));
  EXPECT_EQ(result["method"], "nonlinear");
  EXPECT_EQ(result["angles"], "encoder");
  expect_within_4_sigma(result["accelerometer"], default_truth().acc, "accelerometer");
  ASSERT_EQ(result["variants"].size(), 4u);
  // calibrate = ["accelerometer"]: the gyroscopes, seen here only through Earth rate, are not
  // solved — in the main result nor in any variant.
  EXPECT_EQ(result["gyroscope"]["identifiable"], false) << result["gyroscope"].dump();
  for (const auto& v : result["variants"])
    EXPECT_EQ(v["gyroscope"]["identifiable"], false) << v.dump();
  const auto record = nlohmann::json::parse(read_text(dir + "/record.json"));
  EXPECT_EQ(record["id"], id);
  EXPECT_EQ(record["dut"], "SN-1");
  EXPECT_EQ(record["config_sha256"], "test-config-hash");
  EXPECT_EQ(record["outcome"], "pass");
  EXPECT_EQ(record["parameters"].size(), 9u);  // 3 groups × 3 components with a limit
  EXPECT_GT(rig.table_->heartbeats(), 0u);
}

TEST(SessionEngine, LimitsJudgeTheOutcome) {
  Rig rig;
  // The truth's accelerometer bias z is 0.05 m/s²: a 0.01 limit must fail it.
  rig.write_plan("tight", static_plan("tight", 0.2, "[limits]\naccelerometer = {bias = 0.01}"));
  const std::string id = rig.create({{"plan", "tight"}});
  const auto j = rig.run_to_end(id);
  ASSERT_EQ(j["state"], "done");
  EXPECT_EQ(j["outcome"], "fail");
  const auto record = nlohmann::json::parse(read_text(rig.session_path(id) + "/record.json"));
  int failed = 0;
  for (const auto& p : record["parameters"]) failed += p["pass"] ? 0 : 1;
  EXPECT_GE(failed, 1);
}

TEST(SessionEngine, DemoPlanWithRateStepsCalibratesBothTriads) {
  Rig rig;
  rig.write_plan("demo", demo_plan_fast());
  const std::string id = rig.create({{"plan", "demo"}});
  const auto j = rig.run_to_end(id, 150.0);
  ASSERT_EQ(j["state"], "done") << j.dump();
  const std::string dir = rig.session_path(id);
  const auto positions = formats::parse_positions_csv(read_text(dir + "/positions.csv"), "p");
  ASSERT_EQ(positions.size(), 24u);
  // A rate step: kind rate, table rate in body axes = spin axis · rate (independent check
  // through the fake's own kinematics), spinning axis's commanded angle = its start encoder.
  const auto& r = positions[12];
  EXPECT_EQ(r.kind, calibration::StepKind::rate_step);
  const std::vector<double> angles = {r.enc_deg.at("outer"), r.enc_deg.at("inner")};
  const Eigen::Vector3d expected = rig.stand_->table_rate_body_radps(angles, {600.0, 0.0});
  EXPECT_LT((r.rate_body_radps - expected).norm(), 1e-9);
  const auto result = nlohmann::json::parse(read_text(dir + "/result.json"));
  expect_within_4_sigma(result["accelerometer"], default_truth().acc, "accelerometer");
  expect_within_4_sigma(result["gyroscope"], default_truth().gyro, "gyroscope");
}

TEST(SessionEngine, OneFailedReadIsRetriedAndTheSessionFinishes) {
  drivers::FakeTableFaults faults;
  faults.fail_read_at = 40;  // somewhere in the first steps
  Rig rig(faults);
  rig.write_plan("static12", static_plan("static12", 0.2));
  const std::string id = rig.create({{"plan", "static12"}});
  const auto j = rig.run_to_end(id);
  EXPECT_EQ(j["state"], "done") << j.dump();
  EXPECT_GE(rig.table_->error_count(), 1u);
}

TEST(SessionEngine, LostLinkFailsCleanlyAndKeepsFinishedSteps) {
  drivers::FakeTableFaults faults;
  faults.link_lost_at = 400;  // ~100 reads a step at poll_interval 10 ms: a few steps in
  Rig rig(faults);
  rig.write_plan("static12", static_plan("static12", 0.2));
  const std::string id = rig.create({{"plan", "static12"}});
  const auto j = rig.run_to_end(id);
  ASSERT_EQ(j["state"], "failed") << j.dump();
  EXPECT_NE(j["error"].get<std::string>().find("link lost"), std::string::npos) << j.dump();
  const int done = j["step"];
  EXPECT_GT(done, 0);
  EXPECT_LT(done, 12);
  EXPECT_GE(rig.table_->stops(), 1u);  // the stop was attempted
  const auto positions =
      formats::parse_positions_csv(read_text(rig.session_path(id) + "/positions.csv"), "p");
  EXPECT_EQ(static_cast<int>(positions.size()), done);
  const auto record = nlohmann::json::parse(read_text(rig.session_path(id) + "/record.json"));
  EXPECT_EQ(record["outcome"], "error");
}

TEST(SessionEngine, FaultBitStopsTheTableAndFails) {
  drivers::FakeTableFaults faults;
  faults.fault_bit_at = 100;
  Rig rig(faults);
  rig.write_plan("static12", static_plan("static12", 0.2));
  const std::string id = rig.create({{"plan", "static12"}});
  const auto j = rig.run_to_end(id);
  ASSERT_EQ(j["state"], "failed");
  EXPECT_NE(j["error"].get<std::string>().find("fault"), std::string::npos);
  EXPECT_GE(rig.table_->stops(), 1u);
  // The table really stopped: its axes hold where they were.
  const auto a = rig.stand_->read(drivers::monotonic_now_ns());
  const auto b = rig.stand_->read(drivers::monotonic_now_ns() + 500'000'000);
  EXPECT_EQ(a[0].angle_deg, b[0].angle_deg);
  EXPECT_EQ(a[1].angle_deg, b[1].angle_deg);
}

TEST(SessionEngine, InterlockOpenMeansNoMotion) {
  drivers::FakeTableFaults faults;
  faults.interlock_open = true;
  Rig rig(faults);
  rig.write_plan("static12", static_plan("static12", 0.2));
  const std::string id = rig.create({{"plan", "static12"}});
  const auto j = rig.run_to_end(id);
  ASSERT_EQ(j["state"], "failed");
  EXPECT_NE(j["error"].get<std::string>().find("interlock"), std::string::npos);
  EXPECT_EQ(rig.table_->moves(), 0u);
}

TEST(SessionEngine, ImuStallStopsTheTable) {
  drivers::FakeImuOptions imu;
  imu.stall_after_samples = 300;  // 1.5 s at 200 Hz: a few steps in
  Rig rig({}, imu);
  rig.write_plan("static12", static_plan("static12", 0.2));
  const std::string id = rig.create({{"plan", "static12"}});
  const auto j = rig.run_to_end(id);
  ASSERT_EQ(j["state"], "failed");
  EXPECT_NE(j["error"].get<std::string>().find("IMU stalled"), std::string::npos) << j.dump();
  EXPECT_GE(rig.table_->stops(), 1u);
}

TEST(SessionEngine, AbortStopsTheTable) {
  Rig rig;
  rig.write_plan("static12", static_plan("static12", 0.5));
  const std::string id = rig.create({{"plan", "static12"}});
  rig.run_until(id, [](const nlohmann::json& j) { return j["step"] >= 2; });
  EXPECT_EQ(rig.backend_->session_action(id, "abort").status, 202);
  const auto j = rig.run_to_end(id);
  EXPECT_EQ(j["state"], "aborted");
  EXPECT_GE(rig.table_->stops(), 1u);
  EXPECT_EQ(rig.backend_->session_action(id, "abort").status, 409);  // already over
  const auto record = nlohmann::json::parse(read_text(rig.session_path(id) + "/record.json"));
  EXPECT_EQ(record["outcome"], "aborted");
}

TEST(SessionEngine, PromptWaitsForConfirm) {
  Rig rig;
  std::string plan = static_plan("prompted", 0.2);
  plan += "[[step]]\nprompt = \"Turn the IMU on its side\"\n";
  rig.write_plan("prompted", plan);
  const std::string id = rig.create({{"plan", "prompted"}});
  EXPECT_EQ(rig.backend_->session_action(id, "confirm").status, 409);  // not waiting yet
  auto j = rig.run_until(id, [](const nlohmann::json& j) { return j["state"] == "waiting"; });
  ASSERT_EQ(j["state"], "waiting");
  EXPECT_EQ(j["prompt"], "Turn the IMU on its side");
  EXPECT_EQ(j["step"], 12);
  EXPECT_EQ(rig.backend_->session_action(id, "confirm").status, 200);
  j = rig.run_to_end(id);
  ASSERT_EQ(j["state"], "done") << j.dump();
  const auto positions =
      formats::parse_positions_csv(read_text(rig.session_path(id) + "/positions.csv"), "p");
  ASSERT_EQ(positions.size(), 13u);
  // The prompt step's attitude comes from the measurement: its "up" is the measured force
  // direction (to the accelerometer errors, ~5e-3 rad here).
  const Eigen::Matrix3d A = calibration::dcm_from_quaternion(positions[12].q_encoder);
  EXPECT_LT((A * Eigen::Vector3d::UnitZ() - positions[12].acc_mean_mps2.normalized()).norm(), 1e-9);
}

TEST(SessionEngine, AdmissionErrors) {
  Rig rig;
  rig.write_plan("static12", static_plan("static12", 0.3));
  rig.write_plan("six", read_text(std::string(CALSTAND_SOURCE_DIR) + "/plans/six-position.toml"));
  std::string too_fast = static_plan("far", 0.3);
  too_fast += "[[step]]\nangles_deg = {outer = 0.0}\nrate_dps = {inner = 900.0}\nrevolutions = 1\n";
  rig.write_plan("far", too_fast);

  auto status = [&](const nlohmann::json& body) {
    return rig.backend_->create_session(body).status;
  };
  EXPECT_EQ(status(nlohmann::json::array()), 400);
  EXPECT_EQ(status({{"dut", "x"}}), 400);
  EXPECT_EQ(status({{"plan", 3}}), 400);
  EXPECT_EQ(status({{"plan", "static12"}, {"colour", "red"}}), 400);
  EXPECT_EQ(status({{"plan", "../etc/passwd"}}), 400);
  EXPECT_EQ(status({{"plan", "nope"}}), 404);
  EXPECT_EQ(status({{"plan", {{"name", "bad"}, {"dwell_s", -1}}}}), 400);
  const auto far = rig.backend_->create_session({{"plan", "far"}});
  EXPECT_EQ(far.status, 422);
  EXPECT_NE(far.body.find("inner"), std::string::npos) << far.body;
  // The classic six-position plan: the non-orthogonality pairs are unobservable.
  const auto six = rig.backend_->create_session({{"plan", "six"}});
  EXPECT_EQ(six.status, 422);
  EXPECT_NE(six.body.find("nonorthogonality"), std::string::npos) << six.body;
  EXPECT_EQ(rig.backend_->list_sessions().body.find("\"id\""), std::string::npos);  // none made

  // An inline plan is accepted, stored as plan.toml, and makes the stand busy.
  nlohmann::json inline_plan = {{"name", "inline"},
                                {"settle_s", 0.05},
                                {"dwell_s", 0.3},
                                {"calibrate", {"accelerometer"}},
                                {"step", nlohmann::json::array()}};
  for (double outer : {0.0, 90.0, 180.0, -90.0})
    for (double inner : {30.0, 150.0, -90.0})
      inline_plan["step"].push_back({{"angles_deg", {{"outer", outer}, {"inner", inner}}}});
  const std::string id = rig.create({{"plan", inline_plan}});
  EXPECT_EQ(status({{"plan", "static12"}}), 409);
  EXPECT_TRUE(fs::exists(rig.session_path(id) + "/plan.toml"));
  EXPECT_EQ(rig.run_to_end(id)["state"], "done");
  EXPECT_EQ(rig.backend_->session_action("nope", "abort").status, 404);
  EXPECT_EQ(rig.backend_->result("nope").status, 404);
  EXPECT_EQ(rig.backend_->result(id).status, 200);
}

TEST(SessionEngine, InterruptedThenResumedGivesTheFullResult) {
  const std::string state_dir = Rig::make_temp_dir();
  std::string id;
  int finished = 0;
  {
    Rig rig({}, {}, default_truth(), state_dir);
    rig.write_plan("static12", static_plan("static12", 0.3));
    id = rig.create({{"plan", "static12"}});
    rig.run_until(id, [](const nlohmann::json& j) { return j["step"] >= 4; });
    rig.shutdown();  // SIGTERM's path
    const auto j = rig.session(id);
    EXPECT_EQ(j["state"], "interrupted");
    finished = j["step"];
    EXPECT_GE(finished, 4);
    EXPECT_GE(rig.table_stops_at_shutdown_, 1u);
    // A crash instead of SIGTERM leaves the index saying "acquiring": write that back.
    SessionRow row = rig.store_->get(id).value().value();
    row.state = SessionState::acquiring;
    ASSERT_TRUE(rig.store_->upsert(row).ok());
  }
  Rig rig({}, {}, default_truth(), state_dir);  // restart: recover() runs in the constructor
  auto j = rig.session(id);
  ASSERT_EQ(j["state"], "interrupted") << j.dump();
  EXPECT_EQ(j["step"], finished);
  EXPECT_EQ(rig.backend_->result(id).status, 409);
  const auto resumed = rig.backend_->session_action(id, "resume");
  ASSERT_EQ(resumed.status, 202) << resumed.body;
  EXPECT_EQ(rig.backend_->session_action(id, "resume").status, 409);
  j = rig.run_to_end(id);
  ASSERT_EQ(j["state"], "done") << j.dump();
  const auto positions =
      formats::parse_positions_csv(read_text(rig.session_path(id) + "/positions.csv"), "p");
  ASSERT_EQ(positions.size(), 12u);
  for (int i = 0; i < 12; ++i) EXPECT_EQ(positions[i].index, i);
  const auto result = nlohmann::json::parse(read_text(rig.session_path(id) + "/result.json"));
  expect_within_4_sigma(result["accelerometer"], default_truth().acc, "accelerometer");
}

TEST(SessionEngine, EventsFollowTheSession) {
  Rig rig;
  rig.write_plan("static12", static_plan("static12", 0.2));
  const std::string id = rig.create({{"plan", "static12"}});
  std::vector<std::string> events;
  int steps = 0;
  ApiReply err;
  auto handle = rig.backend_->subscribe_events(
      id, std::nullopt,
      [&](std::uint64_t, const std::string& e, const nlohmann::json& d) {
        events.push_back(e);
        if (e == "step") {
          ++steps;
          EXPECT_TRUE(d.contains("row"));
        }
        return true;
      },
      err);
  ASSERT_TRUE(handle);
  EXPECT_EQ(rig.backend_->subscribe_events(
                "nope", std::nullopt, [](std::uint64_t, auto&, auto&) { return true; }, err),
            nullptr);
  EXPECT_EQ(err.status, 404);
  rig.run_to_end(id);
  rig.io_.run_for(std::chrono::milliseconds(50));
  ASSERT_FALSE(events.empty());
  EXPECT_EQ(events.front(), "state");
  EXPECT_EQ(events.back(), "end");
  EXPECT_EQ(steps, 12);
}

// The ids of GET …/events (issue 12): one sequence per session, logged in events.jsonl, so that
// a client's Last-Event-ID means the same event after a daemon restart and gets exactly the
// events after it, as they were sent.
TEST(SessionEngine, EventIdsSurviveARestartAndLastEventIdReplaysTheRest) {
  struct Got {
    std::uint64_t id;
    std::string event;
    nlohmann::json data;
  };
  const auto collect = [](std::vector<Got>& into) {
    return [&into](std::uint64_t id, const std::string& e, const nlohmann::json& d) {
      into.push_back({id, e, d});
      return true;
    };
  };
  const std::string dir = Rig::make_temp_dir();
  std::vector<Got> first;
  std::string id;
  {
    Rig rig({}, {}, default_truth(), dir);
    rig.write_plan("static12", static_plan("static12", 0.1));
    id = rig.create({{"plan", "static12"}});
    ApiReply err;
    auto handle = rig.backend_->subscribe_events(id, std::nullopt, collect(first), err);
    ASSERT_TRUE(handle);
    rig.run_to_end(id);
    rig.io_.run_for(std::chrono::milliseconds(50));
  }
  ASSERT_GE(first.size(), 12u + 2u);
  EXPECT_EQ(first.front().event, "state");
  EXPECT_GE(first.front().id, 1u);  // the state now, with the id of the last logged event
  for (std::size_t i = 1; i < first.size(); ++i) EXPECT_EQ(first[i].id, first[i - 1].id + 1) << i;
  EXPECT_EQ(first.back().event, "end");

  Rig rig({}, {}, default_truth(), dir);  // a new daemon on the same state_dir
  const std::size_t k = 5;
  std::vector<Got> replay;
  ApiReply err;
  auto handle = rig.backend_->subscribe_events(id, first[k].id, collect(replay), err);
  ASSERT_TRUE(handle);
  rig.io_.run_for(std::chrono::milliseconds(50));
  ASSERT_EQ(replay.size(), first.size() - k - 1);
  for (std::size_t i = 0; i < replay.size(); ++i) {
    EXPECT_EQ(replay[i].id, first[k + 1 + i].id) << i;
    EXPECT_EQ(replay[i].event, first[k + 1 + i].event) << i;
    EXPECT_EQ(replay[i].data, first[k + 1 + i].data) << i;
  }
  // The log holds the whole history: the first event is the queued state, id 1.
  std::vector<Got> all;
  auto whole = rig.backend_->subscribe_events(id, 0, collect(all), err);
  rig.io_.run_for(std::chrono::milliseconds(50));
  ASSERT_FALSE(all.empty());
  EXPECT_EQ(all.front().id, 1u);
  EXPECT_EQ(all.front().data["state"], "queued");
  EXPECT_EQ(all.back().id, first.back().id);
  // No id, or one beyond the last (not this daemon's): the state now and the end, both with
  // the last id.
  for (const std::optional<std::uint64_t> after :
       {std::optional<std::uint64_t>{}, std::optional<std::uint64_t>{first.back().id + 7}}) {
    std::vector<Got> fresh;
    auto h = rig.backend_->subscribe_events(id, after, collect(fresh), err);
    rig.io_.run_for(std::chrono::milliseconds(50));
    ASSERT_EQ(fresh.size(), 2u);
    EXPECT_EQ(fresh[0].event, "state");
    EXPECT_EQ(fresh[1].event, "end");
    EXPECT_EQ(fresh[0].id, first.back().id);
    EXPECT_EQ(fresh[1].id, first.back().id);
    EXPECT_EQ(fresh[1].data["state"], "done");
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace calstand::daemon::testing
