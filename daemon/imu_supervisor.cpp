#include "daemon/imu_supervisor.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <boost/asio/post.hpp>

namespace calstand::daemon {

namespace {
constexpr std::chrono::milliseconds kBackoffMin{200};
constexpr std::chrono::milliseconds kBackoffMax{5000};
constexpr std::chrono::milliseconds kWatchPeriod{250};
}  // namespace

const char* to_string(ImuSupervisor::State s) {
  switch (s) {
    case ImuSupervisor::State::stopped:
      return "stopped";
    case ImuSupervisor::State::starting:
      return "starting";
    case ImuSupervisor::State::streaming:
      return "streaming";
    case ImuSupervisor::State::reopening:
      return "reopening";
  }
  return "?";
}

ImuSupervisor::ImuSupervisor(boost::asio::io_context& io,
                             std::unique_ptr<drivers::ImuSource> source,
                             drivers::ImuSource::SampleHandler on_sample,
                             drivers::ImuSource::ErrorHandler on_error, double stall_reopen_s)
    : io_(io),
      source_(std::move(source)),
      on_sample_(std::move(on_sample)),
      on_error_(std::move(on_error)),
      stall_reopen_s_(stall_reopen_s),
      retry_(io),
      watch_(io) {}

ImuSupervisor::~ImuSupervisor() {
  *alive_ = false;
  stop();
}

void ImuSupervisor::start() {
  if (state_ != State::stopped) return;
  state_ = State::starting;
  open();
  arm_watch();
}

void ImuSupervisor::stop() {
  state_ = State::stopped;
  retry_.cancel();
  watch_.cancel();
  source_->stop();
}

void ImuSupervisor::open() {
  ++opens_;
  std::weak_ptr<bool> alive = alive_;
  auto ok = source_->start(
      io_,
      [this, alive](const drivers::ImuSample& s) {
        if (alive.expired()) return;
        if (state_ != State::streaming) {
          spdlog::info("imu {}: streaming", source_->describe());
          state_ = State::streaming;
        }
        backoff_ = std::chrono::milliseconds{0};
        last_sample_ = std::chrono::steady_clock::now();
        on_sample_(s);
      },
      [this, alive](const Error& e) {
        if (alive.expired() || state_ == State::stopped) return;
        on_error_(e);
        // Not from inside the source's own handler: it is still on the stack.
        boost::asio::post(io_, [this, alive, why = e.message] {
          if (!alive.expired() && state_ != State::stopped) on_failure(why);
        });
      });
  if (!ok) {
    on_error_(ok.error());
    on_failure(ok.error().message);
    return;
  }
  last_sample_ = std::chrono::steady_clock::now();  // the stall watch starts at the open
}

void ImuSupervisor::on_failure(const std::string& why) {
  if (state_ == State::reopening && retry_.expiry() > std::chrono::steady_clock::now()) return;
  source_->stop();
  last_error_ = why;
  backoff_ = backoff_.count() == 0 ? kBackoffMin : std::min(backoff_ * 2, kBackoffMax);
  spdlog::warn("imu {}: {}; reopening in {} ms", source_->describe(), why, backoff_.count());
  state_ = State::reopening;
  schedule(backoff_);
}

void ImuSupervisor::schedule(std::chrono::milliseconds delay) {
  next_attempt_ = std::chrono::steady_clock::now() + delay;
  retry_.expires_at(next_attempt_);
  std::weak_ptr<bool> alive = alive_;
  retry_.async_wait([this, alive](const boost::system::error_code& ec) {
    if (ec || alive.expired() || state_ != State::reopening) return;
    ++reopens_;
    open();
  });
}

// A source that stays open but silent (an adapter that lost its CAN channel, an IMU that was
// power-cycled behind a USB adapter that was not) is reopened too: start() sends the adapter
// its open commands again.
void ImuSupervisor::arm_watch() {
  watch_.expires_after(kWatchPeriod);
  std::weak_ptr<bool> alive = alive_;
  watch_.async_wait([this, alive](const boost::system::error_code& ec) {
    if (ec || alive.expired() || state_ == State::stopped) return;
    const double silent_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - last_sample_).count();
    if (state_ != State::reopening && silent_s > stall_reopen_s_)
      on_failure("no sample for " + std::to_string(static_cast<int>(silent_s)) + " s");
    arm_watch();
  });
}

nlohmann::json ImuSupervisor::to_json() const {
  nlohmann::json j = {{"state", to_string(state_)}, {"reopens", reopens_}};
  if (!last_error_.empty()) j["last_error"] = last_error_;
  if (state_ == State::reopening) {
    const double in_s =
        std::chrono::duration<double>(next_attempt_ - std::chrono::steady_clock::now()).count();
    j["next_attempt_in_s"] = std::max(0.0, in_s);
  }
  return j;
}

}  // namespace calstand::daemon
