#pragma once
// A standd without sockets for the engine tests: the reference stand of
// config/standd.example.toml (outer axis East, inner skewed 20°) over a FakeTableDriver and a
// FakeImuSource (kept open by the real ImuSupervisor, as in standd), the real StanddBackend and
// TableWorker, and the io_context run by the test's thread. Truth is set by the test; the fake
// computes the IMU output from its own kinematics.

#include <gtest/gtest.h>

#include <boost/asio/io_context.hpp>
#include <boost/asio/post.hpp>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>

#include "config/load_config.hpp"
#include "config/make_stand_chain.hpp"
#include "daemon/imu_supervisor.hpp"
#include "daemon/sample_buffer.hpp"
#include "daemon/standd_backend.hpp"
#include "daemon/table_worker.hpp"
#include "storage/session_store.hpp"
#include "test_support/fake_imu_source.hpp"
#include "test_support/fake_table_driver.hpp"

namespace calstand::daemon::testing {

inline std::string read_text(const std::string& path) {
  std::ifstream in(path);
  return {std::istreambuf_iterator<char>(in), {}};
}

inline config::StandConfig test_config(const std::string& state_dir) {
  auto cfg =
      config::load_stand_config(std::string(CALSTAND_SOURCE_DIR) + "/config/standd.example.toml");
  cfg.daemon.state_dir = state_dir;
  cfg.daemon.plans_dirs = {state_dir + "/plans"};
  cfg.table.poll_interval_ms = 10;
  cfg.table.move_timeout_s = 10.0;
  for (auto& a : cfg.table.axes) {
    a.max_rate_dps = 720.0;     // fast fake: tests stay short
    a.max_accel_dps2 = 3600.0;  // 600 °/s in 0.17 s
  }
  return cfg;
}

// The reference stand with a cable wrap on the outer axis (±limit_deg instead of slip rings).
inline void limit_outer(config::StandConfig& cfg, double limit_deg) {
  auto& outer = cfg.table.axes[0];
  outer.continuous = false;
  outer.min_deg = -limit_deg;
  outer.max_deg = limit_deg;
}

// Truth of the tests: symmetric M (so the polar factor P is I + M and the scalar method's
// e_j = M_jj, p_jk = 2 M_jk are exactly the truth), biases of a MEMS IMU.
inline drivers::FakeStandTruth default_truth() {
  drivers::FakeStandTruth t;
  t.acc.M << 2e-3, 4e-4, -3e-4, 4e-4, -1.5e-3, 2e-4, -3e-4, 2e-4, 1e-3;
  t.acc.B << 0.03, -0.02, 0.05;
  t.acc.noise_sd = 0.003;
  t.gyro.M << 3e-3, 5e-4, 2e-4, 5e-4, -2e-3, -4e-4, 2e-4, -4e-4, 1.5e-3;
  t.gyro.B << 2e-3, -1e-3, 1.5e-3;
  t.gyro.noise_sd = 3e-4;
  t.seed = 20261212;
  return t;
}

class Rig {
 public:
  using Adjust = std::function<void(config::StandConfig&)>;
  explicit Rig(drivers::FakeTableFaults faults = {}, drivers::FakeImuOptions imu_options = {},
               drivers::FakeStandTruth truth = default_truth(), std::string state_dir = {},
               const Adjust& adjust = {})
      : state_dir_(state_dir.empty() ? make_temp_dir() : std::move(state_dir)),
        cfg_(adjusted(test_config(state_dir_), adjust)),
        chain_(config::make_stand_chain(cfg_)),
        stand_(std::make_shared<drivers::FakeStand>(cfg_, truth)) {
    std::filesystem::create_directories(state_dir_ + "/plans");
    std::filesystem::create_directories(state_dir_ + "/sessions");
    auto table = std::make_unique<drivers::FakeTableDriver>(cfg_.table, stand_, faults);
    table_ = table.get();
    store_.emplace(SessionStore::open(state_dir_ + "/standd.db").value());
    backend_ = std::make_unique<StanddBackend>(io_, cfg_, chain_, *store_, "test-config-hash");
    backend_->recover();
    worker_ = std::make_unique<TableWorker>(
        cfg_, chain_, std::move(table), samples_,
        [this](const SessionUpdate& u) {
          boost::asio::post(io_, [this, u] { backend_->on_update(u); });
          if (after_post) after_post(u);  // on the table thread, after the update is on its way
        },
        [this](const TableSnapshot& s) {
          boost::asio::post(io_, [this, s] { backend_->on_table(s); });
        });
    auto imu = std::make_unique<drivers::FakeImuSource>(stand_, imu_options);
    fake_imu_ = imu.get();
    imu_ = std::make_unique<ImuSupervisor>(
        io_, std::move(imu), [this](const drivers::ImuSample& s) { samples_.push(s); },
        [this](const Error& e) { samples_.report_error(e.message); }, 5.0);
    backend_->attach(worker_.get(), &imu_->source(), &samples_, imu_.get());
    imu_->start();
    worker_->start();
  }
  ~Rig() { shutdown(); }

  // SIGTERM's path: interrupt the session, stop the table, drain the worker's last posts.
  void shutdown() {
    if (!worker_) return;
    worker_->request_shutdown();
    while (!worker_->finished()) io_.run_for(std::chrono::milliseconds(10));
    worker_->join();
    io_.run_for(std::chrono::milliseconds(20));
    imu_->stop();
    table_stops_at_shutdown_ = table_->stops();  // the worker owns the driver: gone below
    worker_.reset();
    table_ = nullptr;
  }

  static config::StandConfig adjusted(config::StandConfig cfg, const Adjust& adjust) {
    if (adjust) adjust(cfg);
    return cfg;
  }

  static std::string make_temp_dir() {
    std::string tmpl = (std::filesystem::temp_directory_path() / "standd-test-XXXXXX").string();
    return mkdtemp(tmpl.data());
  }

  void write_plan(const std::string& name, const std::string& text) {
    std::ofstream(state_dir_ + "/plans/" + name + ".toml") << text;
  }

  nlohmann::json session(const std::string& id) {
    return nlohmann::json::parse(backend_->get_session(id).body);
  }

  // Runs the io_context until pred(session JSON) holds or timeout_s passes; returns the JSON.
  nlohmann::json run_until(const std::string& id,
                           const std::function<bool(const nlohmann::json&)>& pred,
                           double timeout_s = 60.0) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    auto j = session(id);
    while (!pred(j) && std::chrono::steady_clock::now() < end) {
      io_.run_for(std::chrono::milliseconds(20));
      j = session(id);
    }
    return j;
  }
  nlohmann::json run_to_end(const std::string& id, double timeout_s = 90.0) {
    return run_until(
        id,
        [](const nlohmann::json& j) {
          const std::string s = j["state"];
          return s == "done" || s == "failed" || s == "aborted" || s == "interrupted";
        },
        timeout_s);
  }

  std::string create(const nlohmann::json& body) {
    const ApiReply r = backend_->create_session(body);
    EXPECT_EQ(r.status, 201) << r.body;
    return r.status == 201 ? nlohmann::json::parse(r.body)["id"].get<std::string>() : "";
  }

  std::string session_path(const std::string& id) const { return state_dir_ + "/sessions/" + id; }

  // Set before the first session: runs on the table thread after each update is posted (a
  // test can stall the table thread there, as a loaded machine would).
  std::function<void(const SessionUpdate&)> after_post;

  const std::string state_dir_;
  config::StandConfig cfg_;
  calibration::StandChain chain_;
  std::shared_ptr<drivers::FakeStand> stand_;
  drivers::FakeTableDriver* table_ = nullptr;  // owned by worker_; null after shutdown()
  uint64_t table_stops_at_shutdown_ = 0;
  boost::asio::io_context io_;
  SampleBuffer samples_;
  std::unique_ptr<ImuSupervisor> imu_;  // owns the fake IMU below
  drivers::FakeImuSource* fake_imu_ = nullptr;
  std::optional<SessionStore> store_;
  std::unique_ptr<StanddBackend> backend_;
  std::unique_ptr<TableWorker> worker_;
};

// The 12 static attitudes of plans/demo.toml, short settle and dwell for the fake; `extra`
// after the plan's keys, `first_step` before the twelve.
inline std::string static_plan(const std::string& name, double dwell_s,
                               const std::string& extra = "", const std::string& first_step = "") {
  std::string p = "name = \"" + name + "\"\nsettle_s = 0.05\ndwell_s = " + std::to_string(dwell_s) +
                  "\ncalibrate = [\"accelerometer\"]\n" + extra + "\n" + first_step + "\n";
  for (double outer : {0.0, 90.0, 180.0, -90.0})
    for (double inner : {30.0, 150.0, -90.0})
      p += "[[step]]\nangles_deg = {outer = " + std::to_string(outer) +
           ", inner = " + std::to_string(inner) + "}\n";
  return p;
}

}  // namespace calstand::daemon::testing
