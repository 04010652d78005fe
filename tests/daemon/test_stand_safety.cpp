// The motion envelope and the stand's condition, against the in-process fakes: travel refused
// at admission, a plan that only fits with k·360° equivalents running within the limits, the
// runtime guard stopping a drive that turns further than told, latched faults that block new
// sessions until POST /v1/stand/reset, a drive watchdog tripped by a lost heartbeat that the
// session names, health that follows readiness, resume planned again from where the table
// stands, the IMU reopened after its stream ended, and one daemon per state directory.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "daemon/imu_supervisor.hpp"
#include "daemon/instance_lock.hpp"
#include "formats/positions_csv.hpp"
#include "rig.hpp"

namespace calstand::daemon::testing {
namespace {

// Spins of +1, −1, +2, −2 revolutions of the outer axis from 300° (the motion-envelope
// issue's plan), then statics so the accelerometer is observable; accelerometer only.
std::string spins_plan(double rate_dps) {
  std::string p =
      "name = \"spins\"\nsettle_s = 0.05\ndwell_s = 0.2\ncalibrate = [\"accelerometer\"]\n";
  for (double outer : {0.0, 90.0, 180.0, -90.0})
    for (double inner : {30.0, 150.0, -90.0})
      p += "[[step]]\nangles_deg = {outer = " + std::to_string(outer) +
           ", inner = " + std::to_string(inner) + "}\n";
  p += "[[step]]\nangles_deg = {outer = 300.0, inner = 0.0}\n";
  for (double revs : {1.0, -1.0, 2.0, -2.0})
    p += "[[step]]\nangles_deg = {inner = 0.0}\nrate_dps = {outer = " +
         std::to_string(revs > 0 ? rate_dps : -rate_dps) +
         "}\nrevolutions = " + std::to_string(static_cast<int>(std::abs(revs))) + "\n";
  return p;
}

ApiReply reset_now(Rig& rig, const std::string& who = "test") {
  std::optional<ApiReply> got;
  rig.backend_->stand_reset(who, [&](ApiReply r) { got = std::move(r); });
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(15);
  while (!got && std::chrono::steady_clock::now() < end)
    rig.io_.run_for(std::chrono::milliseconds(20));
  return got.value_or(ApiReply::error(599, "no answer"));
}

// Runs the io_context until the backend's table snapshot (GET /v1/stand) satisfies pred.
bool wait_stand(Rig& rig, const std::function<bool(const nlohmann::json&)>& pred,
                double timeout_s = 10) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < end) {
    rig.io_.run_for(std::chrono::milliseconds(20));
    if (pred(nlohmann::json::parse(rig.backend_->stand().body))) return true;
  }
  return false;
}

TEST(StandSafety, PlanWhoseSpinsAddUpRunsWithinTheLimits) {
  Rig rig({}, {}, default_truth(), {}, [](config::StandConfig& c) { limit_outer(c, 720.0); });
  rig.write_plan("spins", spins_plan(360.0));
  const std::string id = rig.create({{"plan", "spins"}});
  const auto j = rig.run_to_end(id, 120.0);
  ASSERT_EQ(j["state"], "done") << j.dump();
  const auto ext = rig.stand_->extremes_deg();
  EXPECT_GE(ext[0].first, -720.0);
  EXPECT_LE(ext[0].second, 720.0);
  // The +2 revolutions spin alone turns more than 720°: it cannot have started near 300°.
  EXPECT_GT(ext[0].second - ext[0].first, 1000.0);
}

TEST(StandSafety, TravelThatCannotFitIsRefusedWith422NamingTheAxis) {
  Rig rig({}, {}, default_truth(), {}, [](config::StandConfig& c) {
    limit_outer(c, 720.0);
    c.table.axes[1].continuous = false;  // inner: a tilt of ±90°
    c.table.axes[1].min_deg = -90.0;
    c.table.axes[1].max_deg = 90.0;
    c.table.axes[1].encoder_modulo_deg.reset();
  });
  // 200° on a ±90° axis: no equivalent fits.
  rig.write_plan("tilt", "name = \"tilt\"\n[[step]]\nangles_deg = {outer = 0.0, inner = 200.0}\n");
  const auto tilt = rig.backend_->create_session({{"plan", "tilt"}});
  EXPECT_EQ(tilt.status, 422);
  EXPECT_NE(tilt.body.find("step[1].angles_deg.inner"), std::string::npos) << tilt.body;
  EXPECT_NE(tilt.body.find("-160"), std::string::npos) << tilt.body;
  // Five revolutions of the outer axis on ±720°.
  rig.write_plan(
      "long",
      "name = \"long\"\n[[step]]\nangles_deg = {inner = 0.0}\nrate_dps = {outer = 90.0}\n"
      "revolutions = 5\n");
  const auto spin = rig.backend_->create_session({{"plan", "long"}});
  EXPECT_EQ(spin.status, 422);
  EXPECT_NE(spin.body.find("step[1].rate_dps.outer"), std::string::npos) << spin.body;
  EXPECT_NE(spin.body.find("axis outer"), std::string::npos) << spin.body;
}

// A drive that turns at twice the commanded rate (the plan's envelope assumed the rate): the
// guard stops the table before the axis passes its limit, and the session says which axis.
TEST(StandSafety, GuardStopsARunawaySpinBeforeTheSoftLimit) {
  drivers::FakeStandTruth truth = default_truth();
  truth.rate_scale = 2.0;
  Rig rig({}, {}, truth, {}, [](config::StandConfig& c) {
    limit_outer(c, 720.0);
    c.table.axes[0].max_accel_dps2 = 720.0;  // slower braking: a real braking distance
  });
  // The accelerometer's twelve attitudes, then two revolutions at 180 °/s that the plan (and
  // admission) sizes at 954° of travel; the drive turns them at 360 °/s.
  std::string p = spins_plan(360.0);
  p = p.substr(0, p.find("[[step]]\nangles_deg = {outer = 300.0"));
  p += "[[step]]\nangles_deg = {outer = 0.0, inner = 0.0}\nrate_dps = {outer = 180.0}\nrevolutions "
       "= 2\n";
  rig.write_plan("spin", p);
  const std::string id = rig.create({{"plan", "spin"}});
  const auto j = rig.run_to_end(id, 60.0);
  ASSERT_EQ(j["state"], "failed") << j.dump();
  const std::string err = j["error"];
  EXPECT_NE(err.find("axis outer: stopped before its soft limit"), std::string::npos) << err;
  const auto ext = rig.stand_->extremes_deg();
  EXPECT_LE(ext[0].second, 720.0) << "the table passed its soft limit";
  EXPECT_GE(ext[0].first, -720.0);
  // It did spin far: the guard did not stop it at the first poll.
  EXPECT_GT(ext[0].second, 360.0);
}

TEST(StandSafety, LatchedFaultBlocksSessionsUntilAResetClearsIt) {
  drivers::FakeTableFaults faults;
  faults.fault_bit_at = 60;
  Rig rig(faults);
  rig.write_plan(
      "static12",
      "name = \"static12\"\nsettle_s = 0.05\ndwell_s = 0.2\ncalibrate = [\"accelerometer\"]\n" +
          [] {
            std::string s;
            for (double o : {0.0, 90.0, 180.0, -90.0})
              for (double i : {30.0, 150.0, -90.0})
                s += "[[step]]\nangles_deg = {outer = " + std::to_string(o) +
                     ", inner = " + std::to_string(i) + "}\n";
            return s;
          }());
  const std::string id = rig.create({{"plan", "static12"}});
  auto j = rig.run_to_end(id);
  ASSERT_EQ(j["state"], "failed");
  EXPECT_NE(j["error"].get<std::string>().find("axis outer: fault bit set"), std::string::npos)
      << j.dump();
  ASSERT_TRUE(wait_stand(
      rig, [](const nlohmann::json& s) { return s["table"]["axes"]["outer"]["fault"] == true; }));
  // The fault is latched: no new session, no resume, health not ready.
  const auto again = rig.backend_->create_session({{"plan", "static12"}});
  EXPECT_EQ(again.status, 409);
  EXPECT_NE(again.body.find("axis outer holds a latched fault"), std::string::npos) << again.body;
  const auto health = rig.backend_->health();
  EXPECT_EQ(health.status, 503);
  const auto h = nlohmann::json::parse(health.body);
  EXPECT_EQ(h["status"], "degraded");
  EXPECT_EQ(h["faults"][0]["axis"], "outer");
  // A stop does not clear it; the reset does, and says so.
  const uint64_t resets_before = rig.table_->resets();
  const ApiReply reset = reset_now(rig, "unix:pid=1,uid=0");
  ASSERT_EQ(reset.status, 200) << reset.body;
  const auto rj = nlohmann::json::parse(reset.body);
  EXPECT_EQ(rj["cleared"], nlohmann::json::array({"outer"}));
  EXPECT_TRUE(rj["still_faulted"].empty());
  EXPECT_EQ(rig.table_->resets(), resets_before + 1);  // only the faulted axis
  ASSERT_TRUE(wait_stand(
      rig, [](const nlohmann::json& s) { return s["table"]["axes"]["outer"]["fault"] == false; }));
  EXPECT_EQ(rig.backend_->health().status, 200);
  const std::string id2 = rig.create({{"plan", "static12"}});
  EXPECT_EQ(rig.run_to_end(id2)["state"], "done");
  // Nothing to clear: 200 with nothing cleared.
  const auto none = nlohmann::json::parse(reset_now(rig).body);
  EXPECT_TRUE(none["cleared"].empty());
}

TEST(StandSafety, ResetIsRefusedWhileASessionRuns) {
  Rig rig;
  std::string demo = read_text(std::string(CALSTAND_SOURCE_DIR) + "/plans/demo.toml");
  rig.write_plan("demo", demo);
  const std::string id = rig.create({{"plan", "demo"}});
  rig.run_until(id, [](const nlohmann::json& j) { return j["state"] == "acquiring"; });
  EXPECT_EQ(reset_now(rig).status, 409);
  EXPECT_EQ(rig.backend_->session_action(id, "abort").status, 202);
  rig.run_to_end(id);
}

// No heartbeat reaches the drive any more: its watchdog latches a fault on every axis, and
// the session's error says that the watchdog did it.
TEST(StandSafety, DriveWatchdogTripIsNamedInTheSessionError) {
  drivers::FakeTableFaults faults;
  faults.heartbeat_lost_at = 10;  // 10 periods of 200 ms in
  Rig rig(faults, {}, default_truth(), {}, [](config::StandConfig& c) {
    for (auto& a : c.table.axes) a.status.watchdog_bit.reset();  // the drive says nothing
  });
  std::string p = "name = \"s\"\nsettle_s = 0.05\ndwell_s = 1.0\ncalibrate = [\"accelerometer\"]\n";
  for (double o : {0.0, 90.0, 180.0, -90.0})
    for (double i : {30.0, 150.0, -90.0})
      p += "[[step]]\nangles_deg = {outer = " + std::to_string(o) +
           ", inner = " + std::to_string(i) + "}\n";
  rig.write_plan("s", p);
  const std::string id = rig.create({{"plan", "s"}});
  const auto j = rig.run_to_end(id, 60.0);
  ASSERT_EQ(j["state"], "failed") << j.dump();
  const std::string err = j["error"];
  EXPECT_NE(err.find("fault bit set"), std::string::npos) << err;
  EXPECT_NE(err.find("watchdog"), std::string::npos) << err;
  EXPECT_NE(err.find("no heartbeat reached it"), std::string::npos) << err;
}

TEST(StandSafety, WatchdogBitIsReportedWhenTheDriveHasOne) {
  drivers::FakeTableFaults faults;
  faults.heartbeat_lost_at = 10;
  Rig rig(faults);  // the reference stand has watchdog_bit = 3
  ASSERT_TRUE(wait_stand(
      rig,
      [](const nlohmann::json& s) { return s["table"]["axes"]["outer"].value("watchdog", false); },
      15));
  const auto h = nlohmann::json::parse(rig.backend_->health().body);
  EXPECT_EQ(h["faults"][0]["watchdog"], true);
  rig.table_->set_heartbeat_lost(false);
}

// After an interruption the table stands somewhere else (an operator moved it, a drive
// crept): the rest of the plan is planned from there.
TEST(StandSafety, ResumeIsPlannedFromWhereTheTableStands) {
  const std::string state_dir = Rig::make_temp_dir();
  std::string id;
  auto limited = [](config::StandConfig& c) { limit_outer(c, 720.0); };
  {
    Rig rig({}, {}, default_truth(), state_dir, limited);
    rig.write_plan("spins", spins_plan(360.0));
    id = rig.create({{"plan", "spins"}});
    rig.run_until(
        id, [](const nlohmann::json& j) { return j["step"] >= 13; }, 60);
    rig.shutdown();
    ASSERT_EQ(rig.session(id)["state"], "interrupted");
  }
  drivers::FakeStandTruth truth = default_truth();
  truth.start_deg = {700.0, 0.0};  // the restarted stand stands near its limit
  Rig rig({}, {}, truth, state_dir, limited);
  ASSERT_TRUE(wait_stand(rig, [](const nlohmann::json& s) {
    return s["table"]["axes"]["outer"].contains("encoder_deg") &&
           std::abs(s["table"]["axes"]["outer"]["encoder_deg"].get<double>() - 700.0) < 1e-6;
  }));
  const auto r = rig.backend_->session_action(id, "resume");
  ASSERT_EQ(r.status, 202) << r.body;
  const auto j = rig.run_to_end(id, 120);
  ASSERT_EQ(j["state"], "done") << j.dump();
  const auto ext = rig.stand_->extremes_deg();
  EXPECT_LE(ext[0].second, 720.0);
  EXPECT_GE(ext[0].first, -720.0);
}

TEST(StandSafety, HealthIsReadyOnlyWithTableAndImu) {
  drivers::FakeImuOptions imu;
  imu.stall_after_samples = 100;  // 0.5 s at 200 Hz
  Rig rig({}, imu);
  ASSERT_TRUE(
      wait_stand(rig, [](const nlohmann::json& s) { return s["table"]["connected"] == true; }));
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  ApiReply h = rig.backend_->health();
  while (h.status == 200 && std::chrono::steady_clock::now() < end) {
    rig.io_.run_for(std::chrono::milliseconds(50));
    h = rig.backend_->health();
  }
  ASSERT_EQ(h.status, 503) << h.body;
  const auto j = nlohmann::json::parse(h.body);
  EXPECT_EQ(j["ready"], false);
  EXPECT_EQ(j["imu_streaming"], false);
  EXPECT_NE(j["problems"].dump().find("IMU: not streaming"), std::string::npos) << j.dump();
}

// The stand loses power while standd is idle: the table link and the IMU stream go, and come
// back by themselves (the supervisor reopens the IMU, the worker reconnects); the next
// session runs.
TEST(StandSafety, PowerCycleWhileIdleRecoversByItself) {
  Rig rig;
  auto health = [&] { return rig.backend_->health().status; };
  const auto wait_health = [&](int want, double timeout_s) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    while (health() != want && std::chrono::steady_clock::now() < end)
      rig.io_.run_for(std::chrono::milliseconds(20));
    return health() == want;
  };
  ASSERT_TRUE(wait_health(200, 10));
  rig.table_->power_off_for(1500);
  rig.fake_imu_->power_off_for(1500);
  ASSERT_TRUE(wait_health(503, 5));
  // The table's link and the IMU's stream are noticed apart: 503 may come from either first.
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (rig.imu_->state() != ImuSupervisor::State::reopening &&
         std::chrono::steady_clock::now() < end)
    rig.io_.run_for(std::chrono::milliseconds(20));
  EXPECT_EQ(rig.imu_->state(), ImuSupervisor::State::reopening);
  ASSERT_TRUE(wait_health(200, 20)) << rig.backend_->health().body;
  EXPECT_GE(rig.imu_->reopens(), 1u);
  std::string p = "name = \"s\"\nsettle_s = 0.05\ndwell_s = 0.2\ncalibrate = [\"accelerometer\"]\n";
  for (double o : {0.0, 90.0, 180.0, -90.0})
    for (double i : {30.0, 150.0, -90.0})
      p += "[[step]]\nangles_deg = {outer = " + std::to_string(o) +
           ", inner = " + std::to_string(i) + "}\n";
  rig.write_plan("s", p);
  const std::string id = rig.create({{"plan", "s"}});
  EXPECT_EQ(rig.run_to_end(id)["state"], "done");
}

// An ImuSource whose stream ends after a number of samples, for the supervisor.
class EndingImu final : public drivers::ImuSource {
 public:
  explicit EndingImu(boost::asio::io_context& io) : timer_(io) {}
  ~EndingImu() override { stop(); }
  Result<void> start(boost::asio::io_context&, SampleHandler s, ErrorHandler e) override {
    ++starts;
    if (starts == 2) return Error{"device not found (unplugged)"};  // the first reopen fails
    on_sample_ = std::move(s);
    on_error_ = std::move(e);
    running_ = true;
    sent_ = 0;
    arm();
    return success();
  }
  void stop() override {
    running_ = false;
    timer_.cancel();
  }
  drivers::ImuStats stats() const override { return {}; }
  std::string describe() const override { return "ending imu"; }
  int starts = 0;
  bool running() const { return running_; }

 private:
  void arm() {
    timer_.expires_after(std::chrono::milliseconds(5));
    timer_.async_wait([this](const boost::system::error_code& ec) {
      if (ec || !running_) return;
      if (++sent_ > 20) return on_error_(Error{"end of stream"});
      drivers::ImuSample s;
      s.t_ns = drivers::monotonic_now_ns();
      on_sample_(s);
      arm();
    });
  }
  boost::asio::steady_timer timer_;
  SampleHandler on_sample_;
  ErrorHandler on_error_;
  bool running_ = false;
  int sent_ = 0;
};

TEST(ImuSupervisor, ReopensAfterTheStreamEndsWithBackOffAndStopsForGood) {
  boost::asio::io_context io;
  auto source = std::make_unique<EndingImu>(io);
  EndingImu* imu = source.get();
  int samples = 0, errors = 0;
  {
    ImuSupervisor sup(
        io, std::move(source), [&](const drivers::ImuSample&) { ++samples; },
        [&](const Error&) { ++errors; }, 60.0);
    sup.start();
    const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    while (imu->starts < 4 && std::chrono::steady_clock::now() < end)
      io.run_for(std::chrono::milliseconds(10));
    EXPECT_GE(imu->starts, 4);  // open, failed reopen, reopen, reopen …
    EXPECT_GE(samples, 40);     // two streams' worth at least
    EXPECT_GE(errors, 3);       // each end and the failed open reported
    EXPECT_GE(sup.reopens(), 3u);
    EXPECT_EQ(sup.to_json()["last_error"].is_string(), true);
  }
  // Destroyed before the io_context: the source is stopped, nothing of it runs afterwards.
  const int before = samples;
  io.run_for(std::chrono::milliseconds(100));
  EXPECT_EQ(samples, before);
}

TEST(InstanceLock, OneHolderAtATimeAndTheRefusalNamesIt) {
  const std::string dir = Rig::make_temp_dir();
  auto first = InstanceLock::acquire(dir, "standd");
  ASSERT_TRUE(first.ok()) << first.error().message;
  EXPECT_EQ(InstanceLock::holder(dir), static_cast<long>(::getpid()));
  auto second = InstanceLock::acquire(dir, "standd --probe");
  ASSERT_FALSE(second.ok());
  EXPECT_NE(second.error().message.find("held by standd pid " + std::to_string(::getpid())),
            std::string::npos)
      << second.error().message;
  { auto gone = std::move(*first); }  // released with its descriptor
  EXPECT_FALSE(InstanceLock::holder(dir).has_value());
  EXPECT_TRUE(InstanceLock::acquire(dir, "standd").ok());
  std::filesystem::remove_all(dir);
}

// GET /v1/stand names the axes in the config's order (a JSON object has none; the dashboard
// lists them so) and carries the latest sample. At rest the fake IMU reads |f| = g through its
// truth: |B| = 0.062 m/s², scale errors ≤ 2e-3 (0.02 m/s²), noise 0.003 m/s² (3σ 0.009): within
// 0.1 m/s² of g. The gyroscopes read Earth rate plus |B| = 2.7e-3 rad/s, noise 3e-4: below 5e-3.
TEST(StandSafety, StandViewListsTheAxesInConfigOrderWithTheLatestSample) {
  Rig rig;
  ASSERT_TRUE(wait_stand(rig, [](const nlohmann::json& s) {
    return s["imu"].contains("last_sample") && s["table"]["axes"]["outer"].contains("encoder_deg");
  }));
  const auto s = nlohmann::json::parse(rig.backend_->stand().body);
  std::vector<std::string> names;
  for (const auto& a : rig.cfg_.table.axes) names.push_back(a.name);
  EXPECT_EQ(s["table"]["axis_order"].get<std::vector<std::string>>(), names);
  const auto norm = [](const nlohmann::json& v) {
    return std::hypot(v[0].get<double>(), v[1].get<double>(), v[2].get<double>());
  };
  EXPECT_NEAR(norm(s["imu"]["last_sample"]["acc_mps2"]), 9.81, 0.1) << s["imu"].dump();
  EXPECT_LT(norm(s["imu"]["last_sample"]["gyro_radps"]), 5e-3) << s["imu"].dump();
}

}  // namespace
}  // namespace calstand::daemon::testing
