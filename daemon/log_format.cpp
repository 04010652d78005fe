#include "daemon/log_format.hpp"

#include <spdlog/spdlog.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <iostream>
#include <nlohmann/json.hpp>

namespace calstand::daemon {

namespace {

std::atomic<bool> g_json{false};

std::string utc_iso8601_ms(spdlog::log_clock::time_point t) {
  const auto since_epoch = t.time_since_epoch();
  const auto s = std::chrono::duration_cast<std::chrono::seconds>(since_epoch);
  const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(since_epoch - s).count();
  const std::time_t tt = static_cast<std::time_t>(s.count());
  std::tm tm{};
  ::gmtime_r(&tt, &tm);
  char buf[40];
  const size_t n = std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%S", &tm);
  std::snprintf(buf + n, sizeof buf - n, ".%03dZ", static_cast<int>(ms));
  return buf;
}

}  // namespace

void JsonLogFormatter::format(const spdlog::details::log_msg& msg, spdlog::memory_buf_t& dest) {
  const auto level = spdlog::level::to_string_view(msg.level);
  nlohmann::ordered_json line = {
      {"time", utc_iso8601_ms(msg.time)},
      {"level", std::string(level.data(), level.size())},
      {"logger", std::string(msg.logger_name.data(), msg.logger_name.size())},
      {"thread", msg.thread_id},
      {"message", std::string(msg.payload.data(), msg.payload.size())},
  };
  const std::string text = line.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  dest.append(text.data(), text.data() + text.size());
  dest.push_back('\n');
}

std::unique_ptr<spdlog::formatter> JsonLogFormatter::clone() const {
  return std::make_unique<JsonLogFormatter>();
}

void set_log_format(config::LogFormat format, bool under_systemd) {
  g_json = format == config::LogFormat::json;
  if (g_json) {
    spdlog::set_formatter(std::make_unique<JsonLogFormatter>());
    return;
  }
  spdlog::set_pattern(under_systemd ? "%l: %v" : "%Y-%m-%dT%H:%M:%S.%e %l: %v");
}

void log_startup_error(const std::string& message) {
  if (g_json) {
    spdlog::error("{}", message);
    spdlog::default_logger()->flush();
    return;
  }
  std::cerr << message << "\n";
}

}  // namespace calstand::daemon
