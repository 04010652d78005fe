#include "api/server/refusal_log.hpp"

#include <spdlog/spdlog.h>

namespace calstand::http {

bool RefusalCounter::note(std::string_view kind, Clock::time_point now) {
  if (!window_start_ || now - *window_start_ >= window_) {
    window_start_ = now;  // a new window: the caller has taken summary() of the last one
    return true;
  }
  auto it = counted_.find(kind);
  if (it == counted_.end()) it = counted_.emplace(std::string(kind), 0).first;
  ++it->second;
  return false;
}

std::optional<std::string> RefusalCounter::summary(Clock::time_point now) {
  if (!window_start_ || now - *window_start_ < window_) return std::nullopt;
  return flush();
}

std::optional<std::string> RefusalCounter::flush() {
  std::uint64_t total = 0;
  std::string kinds;
  for (const auto& [kind, n] : counted_) {
    total += n;
    kinds += (kinds.empty() ? "" : ", ") + std::to_string(n) + " × " + kind;
  }
  counted_.clear();
  const auto start = window_start_;
  window_start_.reset();
  if (total == 0 || !start) return std::nullopt;
  const auto seconds = std::chrono::duration_cast<std::chrono::seconds>(window_).count();
  return "http: " + std::to_string(total) + " more refusals in the last " +
         std::to_string(seconds) + " s: " + kinds;
}

std::optional<RefusalCounter::Clock::time_point> RefusalCounter::window_end() const {
  if (!window_start_) return std::nullopt;
  return *window_start_ + window_;
}

struct RefusalLog::State : std::enable_shared_from_this<RefusalLog::State> {
  State(const boost::asio::any_io_executor& ex, std::chrono::milliseconds window)
      : timer(ex), counter(window) {}

  // The closing line goes out when the window ends, even if no further refusal comes.
  void arm() {
    const auto end = counter.window_end();
    if (armed || !end || !counter.has_counted()) return;
    armed = true;
    timer.expires_at(*end);
    timer.async_wait([weak = weak_from_this()](const boost::system::error_code& ec) {
      const auto self = weak.lock();
      if (!self) return;
      self->armed = false;
      if (ec) return;
      if (auto closing = self->counter.summary(RefusalCounter::Clock::now())) {
        spdlog::warn("{}", *closing);
      }
      self->arm();  // a later window that counted before this handler ran
    });
  }

  boost::asio::steady_timer timer;
  RefusalCounter counter;
  bool armed = false;
};

RefusalLog::RefusalLog(const boost::asio::any_io_executor& executor,
                       std::chrono::milliseconds window)
    : state_(std::make_shared<State>(executor, window)) {}

RefusalLog::~RefusalLog() { flush(); }

void RefusalLog::refused(std::string_view kind, const std::string& line) {
  auto& s = *state_;
  const auto now = RefusalCounter::Clock::now();
  if (auto closing = s.counter.summary(now)) spdlog::warn("{}", *closing);
  if (s.counter.note(kind, now)) {
    spdlog::warn("{}", line);
    return;
  }
  s.arm();
}

void RefusalLog::flush() {
  if (!state_) return;
  state_->timer.cancel();
  state_->armed = false;
  if (auto closing = state_->counter.flush()) spdlog::warn("{}", *closing);
}

}  // namespace calstand::http
