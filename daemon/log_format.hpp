#pragma once
// How standd writes its log ([daemon] log_format, docs/configuration.md): "text" lines for a
// terminal, or one JSON object a line for journald and log shippers. Both go to spdlog's
// default logger (standard output).

#include <spdlog/formatter.h>

#include <memory>
#include <string>

#include "config/stand_config.hpp"

namespace calstand::daemon {

// One JSON object a line: {"time":"2026-12-20T11:27:47.123Z","level":"info","logger":"",
// "thread":1234,"message":"…"}; the time in UTC, the message escaped by nlohmann::json (bytes
// that are not UTF-8 become U+FFFD, so that a device's garbage cannot break the line).
class JsonLogFormatter final : public spdlog::formatter {
 public:
  void format(const spdlog::details::log_msg& msg, spdlog::memory_buf_t& dest) override;
  std::unique_ptr<spdlog::formatter> clone() const override;
};

// The text pattern (short under systemd, where journald adds the time), or the JSON lines.
void set_log_format(config::LogFormat format, bool under_systemd);

// A startup failure's message (a located config or device error): as it is in text mode, as
// an error-level JSON line in JSON mode, so that every line of the stream parses.
void log_startup_error(const std::string& message);

}  // namespace calstand::daemon
