#pragma once
// ImuSupervisor: keeps the IMU stream open, like the table worker keeps the table link.
//
// It owns the ImuSource and runs it on the daemon's io_context. When the source reports an
// error (end of stream: a USB adapter unplugged, a pty whose other side went away; EIO; a
// bus-off) or stays silent for stall_reopen_s, it stops the source and starts it again after
// a back-off (200 ms doubling to 5 s, back to 200 ms once samples flow again). A first start
// that fails is retried the same way: standd comes up without its IMU and reports it (health
// degraded, GET /v1/stand "imu.link"). Every (re)open goes through the source's start(),
// which flushes the line and drops the first read (no stale sample is stamped as new).
//
// Lifetime: construct it after the io_context and destroy it before (declared after it in
// main): the source's descriptor belongs to that io_context. The destructor stops the source;
// no callback runs after it returns. Everything happens on the io_context's thread.

#include <boost/asio/io_context.hpp>
#include <boost/asio/steady_timer.hpp>
#include <chrono>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "drivers/imu_source.hpp"

namespace calstand::daemon {

class ImuSupervisor {
 public:
  enum class State { stopped, starting, streaming, reopening };

  ImuSupervisor(boost::asio::io_context& io, std::unique_ptr<drivers::ImuSource> source,
                drivers::ImuSource::SampleHandler on_sample,
                drivers::ImuSource::ErrorHandler on_error, double stall_reopen_s = 5.0);
  ~ImuSupervisor();
  ImuSupervisor(const ImuSupervisor&) = delete;
  ImuSupervisor& operator=(const ImuSupervisor&) = delete;

  void start();  // opens now, or schedules the next try
  void stop();

  State state() const { return state_; }
  uint64_t reopens() const { return reopens_; }
  const drivers::ImuSource& source() const { return *source_; }
  // For GET /v1/stand: state, reopens, last_error, next_attempt_in_s.
  nlohmann::json to_json() const;

 private:
  void open();
  void on_failure(const std::string& why);
  void schedule(std::chrono::milliseconds delay);
  void arm_watch();

  boost::asio::io_context& io_;
  std::unique_ptr<drivers::ImuSource> source_;
  drivers::ImuSource::SampleHandler on_sample_;
  drivers::ImuSource::ErrorHandler on_error_;
  double stall_reopen_s_;
  boost::asio::steady_timer retry_;
  boost::asio::steady_timer watch_;
  std::shared_ptr<bool> alive_ = std::make_shared<bool>(true);
  State state_ = State::stopped;
  std::chrono::milliseconds backoff_{0};
  std::chrono::steady_clock::time_point next_attempt_{};
  std::chrono::steady_clock::time_point last_sample_{};
  uint64_t reopens_ = 0;
  uint64_t opens_ = 0;
  std::string last_error_;
};

const char* to_string(ImuSupervisor::State s);

}  // namespace calstand::daemon
