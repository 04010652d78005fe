// standd: the calibration stand daemon (docs/api.md). Reads standd.toml, takes the stand's lock
// (state_dir/standd.lock: one daemon per stand), brings up the table (on its own thread, with
// the heartbeat on another) and the IMU and the HTTP API (on the main thread's io_context), and
// runs one session at a time. `--probe` checks a new stand and exits; it refuses while a
// daemon holds the stand.
//
// Exit codes: 0 clean stop (SIGTERM/SIGINT), 1 bad config or a startup failure (the message
// names the file, line and key where it can, or the process holding the stand), 2 usage error.
//
// Lifetimes: objects that run on the io_context (the IMU supervisor and its source, the HTTP
// server, timers) are declared after it, so they are destroyed before it.

#include <spdlog/spdlog.h>
#include <sys/stat.h>

#include <CLI/CLI.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/signal_set.hpp>
#include <boost/asio/steady_timer.hpp>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>

#include "api/server/http_server.hpp"
#include "common/durable_file.hpp"
#include "common/located_error.hpp"
#include "common/token_file.hpp"
#include "common/version.hpp"
#include "config/load_config.hpp"
#include "config/make_stand_chain.hpp"
#include "config/read_text_file.hpp"
#include "daemon/clock.hpp"
#include "daemon/imu_supervisor.hpp"
#include "daemon/instance_lock.hpp"
#include "daemon/lab_delivery.hpp"
#include "daemon/log_format.hpp"
#include "daemon/sample_buffer.hpp"
#include "daemon/standd_backend.hpp"
#include "daemon/systemd_notify.hpp"
#include "daemon/table_worker.hpp"
#include "drivers/make_drivers.hpp"
#include "drivers/probe.hpp"
#include "lab/pg_connection.hpp"
#include "session/session_result.hpp"
#include "storage/config_hash.hpp"
#include "storage/session_store.hpp"

namespace asio = boost::asio;
using namespace calstand;

namespace {

// SIGTERM must leave within 5 s (docs/api.md): the table thread gets this long to stop the table
// and record the session as interrupted; after it the process exits regardless, and the next
// start finds the session non-terminal and marks it interrupted.
constexpr auto kShutdownDeadline = std::chrono::milliseconds(4000);

std::optional<std::string> read_token(const config::StandConfig& cfg) {
  if (cfg.daemon.api.rfind("tcp:", 0) != 0) return std::nullopt;
  auto token = read_token_file(cfg.daemon.token_file, /*strict=*/true);
  if (!token) throw LocatedError(cfg.source_path, 0, "daemon.token_file", token.error().message);
  return token->token;
}

// [lab]: the DSN as libpq parses it and the password file as the sender will read it, so that
// a mistake stops standd at its start, located, rather than every delivery later.
void check_lab(const config::StandConfig& cfg) {
  const config::LabConfig& lab = cfg.lab;
  if (!lab.enabled()) return;
  if (auto ok = lab::check_dsn(lab.database); !ok)
    throw LocatedError(cfg.source_path, lab.database_line, "lab.database", ok.error().message);
  if (!lab.password_file.empty())
    if (auto t = read_token_file(lab.password_file, /*strict=*/true); !t)
      throw LocatedError(cfg.source_path, lab.password_file_line, "lab.password_file",
                         t.error().message);
}

// --probe: refused while a daemon holds the stand (it would take the serial line from under a
// running session); holds the lock itself while it probes.
int run_probe(const config::StandConfig& cfg, double probe_s) {
  std::optional<daemon::InstanceLock> lock;
  if (std::filesystem::is_directory(cfg.daemon.state_dir)) {
    auto l = daemon::InstanceLock::acquire(cfg.daemon.state_dir, "standd --probe");
    if (!l) {
      std::cerr << "standd --probe: " << l.error().message << "\n";
      return 1;
    }
    lock.emplace(std::move(*l));
  }
  auto doc = drivers::probe_stand(cfg, probe_s);
  if (!doc) {
    std::cerr << "standd --probe: " << doc.error().message << "\n";
    return 1;
  }
  std::cout << doc->dump(2) << "\n";
  return 0;
}

// READY=1 once the table link is up and the IMU delivers samples, checked every 100 ms.
void notify_when_ready(asio::steady_timer& timer, daemon::StanddBackend& backend,
                       daemon::SampleBuffer& samples, daemon::SystemdNotifier& notifier) {
  timer.expires_after(std::chrono::milliseconds(100));
  timer.async_wait([&](const boost::system::error_code& ec) {
    if (ec) return;
    if (backend.table_connected() && samples.total_samples() > 0) {
      notifier.ready();
      spdlog::info("standd ready: table and IMU up");
      return;
    }
    notify_when_ready(timer, backend, samples, notifier);
  });
}

// After SIGTERM: wait for the table thread (it stops the table and records the session
// interrupted), then stop the loop; past the deadline, exit regardless.
void wait_for_worker(asio::io_context& io, asio::steady_timer& timer, daemon::TableWorker& worker,
                     int64_t started_ns) {
  timer.expires_after(std::chrono::milliseconds(20));
  timer.async_wait([&io, &timer, &worker, started_ns](const boost::system::error_code&) {
    const bool late =
        daemon::monotonic_now_ns() - started_ns > kShutdownDeadline.count() * 1'000'000;
    if (!worker.finished() && !late) return wait_for_worker(io, timer, worker, started_ns);
    if (!worker.finished()) {
      spdlog::critical("table thread did not stop in time; exiting, session left for recovery");
      std::fflush(nullptr);
      std::_Exit(1);
    }
    worker.join();
    // The worker's last posts (the interrupted state) are queued before this one.
    asio::post(io, [&io] { io.stop(); });
  });
}

// What standd needs before its io_context: drivers, the stand's lock, the session index.
struct Startup {
  std::optional<std::string> token;
  std::unique_ptr<calibration::StandChain> chain;
  std::unique_ptr<drivers::TableDriver> table;
  std::unique_ptr<drivers::ImuSource> imu_source;
  std::string config_sha256;
  std::optional<daemon::InstanceLock> lock;
  std::optional<daemon::SessionStore> store;
};

// false (the reason printed) when standd cannot start.
bool start_up(const config::StandConfig& cfg, const std::string& config_bytes, Startup& s) {
  try {
    s.token = read_token(cfg);
    check_lab(cfg);
    s.chain = std::make_unique<calibration::StandChain>(config::make_stand_chain(cfg));
    s.table = drivers::make_table_driver(cfg.table);
    s.imu_source = drivers::make_imu_source(cfg.imu);
  } catch (const std::exception& e) {
    daemon::log_startup_error(e.what());
    return false;
  }
  s.config_sha256 = daemon::sha256_hex(config_bytes);
  const std::string& state_dir = cfg.daemon.state_dir;
  if (auto ok = make_directory_durably(state_dir + "/sessions"); !ok) {
    daemon::log_startup_error(cfg.source_path + ": daemon.state_dir: " + ok.error().message);
    return false;
  }
  auto lock = daemon::InstanceLock::acquire(state_dir, "standd");
  if (!lock) {
    daemon::log_startup_error("standd: " + lock.error().message);
    return false;
  }
  s.lock.emplace(std::move(*lock));
  auto store = daemon::SessionStore::open(state_dir + "/standd.db");
  if (!store) {
    daemon::log_startup_error(store.error().message);
    return false;
  }
  s.store.emplace(std::move(*store));
  return true;
}

// The daemon proper, from the stand's lock to the last io_context handler.
int run_daemon(const config::StandConfig& cfg, const std::string& config_bytes) {
  Startup up;
  if (!start_up(cfg, config_bytes, up)) return 1;
  const daemon::RunnerOptions options;

  asio::io_context io;
  daemon::SystemdNotifier notifier(io);
  daemon::SampleBuffer samples;
  daemon::StanddBackend backend(io, cfg, *up.chain, *up.store, up.config_sha256);
  // Before recover(): a session that recovery finds finished goes into the outbox too.
  std::unique_ptr<daemon::LabDelivery> lab;
  if (cfg.lab.enabled()) {
    lab = std::make_unique<daemon::LabDelivery>(cfg.lab, cfg.daemon.state_dir + "/standd.db");
    backend.attach_lab(lab.get());
  }
  backend.recover();
  if (lab) {
    lab->start();
    spdlog::info("lab database: {}", cfg.lab.database);
  }
  backend.set_imu_stall_s(options.imu_stall_s);
  backend.on_status = [&](const std::string& s) { notifier.status(s); };

  // The table thread talks to the io_context only through these posts.
  daemon::TableWorker worker(
      cfg, *up.chain, std::move(up.table), samples,
      [&](const daemon::SessionUpdate& u) { asio::post(io, [&, u] { backend.on_update(u); }); },
      [&](const daemon::TableSnapshot& s) { asio::post(io, [&, s] { backend.on_table(s); }); },
      options);
  daemon::ImuSupervisor imu(
      io, std::move(up.imu_source), [&](const drivers::ImuSample& s) { samples.push(s); },
      [&](const Error& e) {
        spdlog::error("imu: {}", e.message);
        samples.report_error(e.message);
      },
      std::max(5.0, 2.0 * options.imu_stall_s));
  backend.attach(&worker, &imu.source(), &samples, &imu);
  imu.start();

  http::HttpServer server(io, backend, cfg.daemon.api, up.token);
  server.serve_static(std::make_shared<http::StaticFiles>(cfg.daemon.www_dir));
  if (!cfg.daemon.www_dir.empty() && !std::filesystem::is_directory(cfg.daemon.www_dir))
    spdlog::warn("dashboard: daemon.www_dir {} is not a directory; / answers 404",
                 cfg.daemon.www_dir);
  if (auto ok = server.start(); !ok) {
    daemon::log_startup_error(cfg.source_path + ": daemon.api: " + ok.error().message);
    return 1;
  }
  worker.start();
  spdlog::info("standd {}: api {}, station {}, stand lock {}", daemon::software_version(),
               server.endpoint(), cfg.daemon.station, up.lock->path());

  asio::steady_timer ready_timer(io);
  notify_when_ready(ready_timer, backend, samples, notifier);
  if (const uint64_t us = notifier.start_watchdog())
    spdlog::info("systemd watchdog every {} ms", us / 1000);

  asio::signal_set signals(io, SIGTERM, SIGINT);
  asio::steady_timer stop_timer(io);
  signals.async_wait([&](const boost::system::error_code& ec, int signo) {
    if (ec) return;
    spdlog::info("signal {}: stopping", signo);
    notifier.stopping();
    notifier.stop_watchdog();
    ready_timer.cancel();
    worker.request_shutdown();
    server.stop();
    imu.stop();
    wait_for_worker(io, stop_timer, worker, daemon::monotonic_now_ns());
  });

  io.run();
  spdlog::info("standd stopped");
  return 0;
}

// `www_dir`: --www, which replaces daemon.www_dir when given (development).
int run(const std::string& config_path, bool probe, double probe_s,
        const std::optional<std::string>& www_dir) {
  config::StandConfig cfg;
  std::string config_bytes;
  try {
    // Read once: the hash in every record is of exactly the bytes that were parsed.
    config_bytes = config::read_text_file(config_path);
    cfg = config::load_stand_config_text(config_bytes, config_path);
    if (www_dir) cfg.daemon.www_dir = *www_dir;
  } catch (const LocatedError& e) {
    std::cerr << e.what() << "\n";
    return 1;
  }
  // Config errors above come before the format is known: they are text lines in either.
  if (!probe)
    daemon::set_log_format(cfg.daemon.log_format, std::getenv("INVOCATION_ID") != nullptr);
  return probe ? run_probe(cfg, probe_s) : run_daemon(cfg, config_bytes);
}

}  // namespace

int main(int argc, char** argv) {
  // Whatever umask standd inherits, its state (sessions, standd.db and its WAL) is 0750/0640.
  ::umask(0027);
  CLI::App app{"standd: calibration stand daemon"};
  app.set_version_flag("--version", version_line("standd"));
  std::string config_path;
  bool probe = false;
  // Long enough that old bytes a USB adapter delivers in a burst after the open are a small
  // part of what the rate is measured on (drivers/imu_common.hpp RateMeter).
  double probe_s = 4.0;
  std::string log_level = "info";
  std::optional<std::string> www_dir;
  app.add_option("--config", config_path, "standd.toml")->required();
  app.add_flag("--probe", probe, "connect to the table and the IMU, print one JSON document, exit");
  app.add_option("--probe-seconds", probe_s, "how long --probe listens to the IMU (default 4)")
      ->check(CLI::PositiveNumber);
  app.add_option("--log-level", log_level, "trace|debug|info|warn|error");
  app.add_option("--www", www_dir,
                 "serve the dashboard from DIR instead of daemon.www_dir (development)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  spdlog::set_level(spdlog::level::from_str(log_level));
  // Text until the config says otherwise ([daemon] log_format).
  daemon::set_log_format(config::LogFormat::text, std::getenv("INVOCATION_ID") != nullptr);
  try {
    return run(config_path, probe, probe_s, www_dir);
  } catch (const std::exception& e) {
    spdlog::critical("{}", e.what());
    return 1;
  }
}
