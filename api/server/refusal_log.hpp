#pragma once
// RefusalLog: the log lines for requests standd refuses (401, 413, 431, malformed, 5xx,
// connections refused or evicted), rate-limited. A client can trigger a refusal as fast as it
// can send; one line each let 149,000 unauthenticated requests write 16 MB of log in 5 s.
// Now the first refusal of a window is logged in full and the rest are counted; when the
// window (5 s) ends, one line gives the count by kind:
//   http: tcp:127.0.0.1:51234 GET /v1/stand: missing or wrong bearer token
//   http: 2999 more refusals in the last 5 s: 2999 × 401 unauthorized
//
// RefusalCounter is the policy on an injected clock (unit-tested without waiting);
// RefusalLog adds spdlog and a timer on the io_context for the closing line.

#include <boost/asio/any_io_executor.hpp>
#include <boost/asio/steady_timer.hpp>
#include <chrono>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

namespace calstand::http {

class RefusalCounter {
 public:
  using Clock = std::chrono::steady_clock;
  explicit RefusalCounter(std::chrono::milliseconds window) : window_(window) {}

  // A refusal of `kind` at `now`. True: log this one in full (the first of a window); false:
  // it is counted for summary().
  bool note(std::string_view kind, Clock::time_point now);
  // The closing line of the window that began before `now - window`, or nullopt when the
  // window is still open or nothing was counted. Resets the counts.
  std::optional<std::string> summary(Clock::time_point now);
  // The closing line now, whatever the window (at stop).
  std::optional<std::string> flush();
  // When the open window ends (for the timer); nullopt when there is none.
  std::optional<Clock::time_point> window_end() const;
  bool has_counted() const { return !counted_.empty(); }

 private:
  std::chrono::milliseconds window_;
  std::optional<Clock::time_point> window_start_;
  std::map<std::string, std::uint64_t, std::less<>> counted_;
};

class RefusalLog {
 public:
  RefusalLog(const boost::asio::any_io_executor& executor,
             std::chrono::milliseconds window = std::chrono::seconds(5));
  ~RefusalLog();
  RefusalLog(const RefusalLog&) = delete;
  RefusalLog& operator=(const RefusalLog&) = delete;

  // `kind` names the refusal in the summary ("401 unauthorized"); `line` is the full message.
  void refused(std::string_view kind, const std::string& line);
  // Logs what is counted and cancels the timer (server stop).
  void flush();

 private:
  struct State;
  std::shared_ptr<State> state_;
};

}  // namespace calstand::http
