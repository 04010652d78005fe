#pragma once
// What every standctl subcommand works with: the parsed options, the output streams, the
// client, and the few helpers that turn the daemon's replies into output and exit codes.

#include <nlohmann/json.hpp>
#include <optional>
#include <ostream>
#include <string>
#include <string_view>

#include "tools/standctl/api_client.hpp"

namespace calstand::standctl {

struct Options {
  std::string api;
  std::string token_file;
  bool json = false;
  std::string id;
  std::string plan;
  std::string dut;
  std::string label;
  bool wait = false;
  std::string junit;
};

// What a command hands back: the exit code, having printed what it had to.
struct Ctx {
  const Options& o;
  std::ostream& out;
  std::ostream& err;
  bool tty;
  std::optional<ApiClient> client;
};

// Prints "standctl: MESSAGE" (terminal-safe) to err; returns exit code 1.
int fail(Ctx& c, const std::string& message);

// "HTTP 409: the daemon's error text" of an error reply.
std::string error_text(const ApiResponse& r);

// A call whose error status ends the command: the response on success (status < 400), else
// nothing with `code` set to the exit code (the message printed).
std::optional<ApiResponse> call(Ctx& c, std::string_view method, std::string_view target, int& code,
                                const std::optional<std::string>& body = std::nullopt);

// The daemon's JSON as standctl works with it: exact for --json (printed with
// terminal_safe_dump), every string terminal-safe for tables and messages.
nlohmann::json safe_for(const Ctx& c, const nlohmann::json& j);
nlohmann::json parse_body(const Ctx& c, const ApiResponse& r);

// A table cell for j[key]: "-" when absent, null or empty; yes/no; numbers formatted.
std::string cell(const nlohmann::json& j, const char* key);

}  // namespace calstand::standctl
