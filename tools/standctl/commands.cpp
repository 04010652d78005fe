#include "tools/standctl/commands.hpp"

#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cstdlib>

#include "common/safe_text.hpp"
#include "common/token_file.hpp"
#include "common/version.hpp"
#include "tools/standctl/subcommands.hpp"

namespace calstand::standctl {

namespace {

constexpr const char* kDefaultApi = "unix:/run/standd/api.sock";
constexpr const char* kDefaultTokenFile = "/etc/standd/token";

// The bearer token: --token-file, else $STANDD_TOKEN_FILE, else /etc/standd/token for a tcp
// address when it is readable; none for a unix socket without either. 0, or the exit code.
int read_token(Ctx& c, std::optional<std::string>& token) {
  std::string token_path = c.o.token_file;
  if (token_path.empty()) {
    if (const char* env = std::getenv("STANDD_TOKEN_FILE"); env && *env) token_path = env;
  }
  const bool tcp = c.o.api.starts_with("tcp:");
  if (token_path.empty() && tcp && ::access(kDefaultTokenFile, R_OK) == 0)
    token_path = kDefaultTokenFile;
  if (token_path.empty()) return 0;
  // The same reader as standd's: what one accepts, the other does (common/token_file.hpp).
  auto file = read_token_file(token_path, /*strict=*/false);
  if (!file) return fail(c, file.error().message);
  if (file->warning) c.err << "standctl: warning: " << *file->warning << "\n";
  token = std::move(file->token);
  return 0;
}

// The first word that is neither an option of standctl (nor its value) nor a subcommand:
// CLI11 would report it as a missing subcommand (docs: README, standctl usage).
std::optional<std::string> unknown_command(CLI::App& app, int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--api" || arg == "--token-file") {
      ++i;  // its value
      continue;
    }
    if (arg == "--") return std::nullopt;
    if (arg.starts_with("-")) continue;
    for (const CLI::App* sub : app.get_subcommands({}))
      if (sub->check_name(arg)) return std::nullopt;
    return arg;
  }
  return std::nullopt;
}

}  // namespace

int standctl_main(int argc, char** argv, std::ostream& out, std::ostream& err, bool tty) {
  Options o;
  if (const char* env = std::getenv("STANDD_API"); env && *env)
    o.api = env;
  else
    o.api = kDefaultApi;

  CLI::App app{"standctl: operate standd, the IMU calibration stand daemon"};
  app.fallthrough();
  app.set_version_flag("--version", version_line("standctl"));
  app.require_subcommand(1, 1);
  app.add_option("--api", o.api,
                 "standd API address, unix:PATH or tcp:HOST:PORT (default $STANDD_API, else " +
                     std::string(kDefaultApi) + ")");
  app.add_option(
      "--token-file", o.token_file,
      "file holding the bearer token (default $STANDD_TOKEN_FILE, else /etc/standd/token for tcp)");
  app.add_flag("--json", o.json, "print the daemon's JSON instead of tables");

  auto* status = app.add_subcommand("status", "daemon, table and IMU state");
  auto* calibrate = app.add_subcommand("calibrate", "start a calibration session");
  calibrate
      ->add_option("--plan", o.plan, "plan name (in the daemon's plans_dirs) or a plan FILE.toml")
      ->required();
  calibrate->add_option("--dut", o.dut, "serial number of the device under test");
  calibrate->add_option("--label", o.label, "free text stored with the session");
  calibrate->add_flag("--wait", o.wait,
                      "follow the session with a live progress bar until it ends");
  auto* sessions = app.add_subcommand("sessions", "list sessions");
  auto* show = app.add_subcommand("show", "one session's state");
  auto* abort = app.add_subcommand("abort", "abort a session (the table stops)");
  auto* resume = app.add_subcommand("resume", "resume an interrupted session at its next step");
  auto* confirm = app.add_subcommand("confirm", "confirm a prompt step (the operator has done it)");
  auto* result = app.add_subcommand("result", "a finished session's calibration");
  result->add_option("--junit", o.junit,
                     "also write a JUnit XML report, one test case a parameter");
  for (auto* sub : {show, abort, resume, confirm, result})
    sub->add_option("ID", o.id, "session id")->required();
  auto* ports =
      app.add_subcommand("ports", "serial ports of this machine (USB VID:PID, serial number)");
  auto* reset =
      app.add_subcommand("reset", "clear the drives' latched faults (command.reset, audit-logged)");
  auto* plans = app.add_subcommand(
      "plans", "the daemon's plans with what they resolve on this stand, or one plan's steps");
  plans->add_option("NAME", o.plan, "a plan's name: its planned steps and angles");
  auto* watch = app.add_subcommand(
      "watch", "follow a session live as calibrate --wait does (a finished one: how it ended)");
  watch->add_option("ID", o.id, "session id")->required();

  if (const auto word = unknown_command(app, argc, argv)) {
    err << "standctl: unknown command '" << terminal_safe(*word) << "' (see standctl --help)\n";
    return 2;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e, out, err);
    return code == 0 ? 0 : 2;
  }

  Ctx c{o, out, err, tty, std::nullopt};
  if (ports->parsed()) return cmd_ports(c);

  std::optional<std::string> token;
  if (const int code = read_token(c, token); code != 0) return code;
  auto client = ApiClient::create(o.api, token);
  if (!client) {
    err << "standctl: " << client.error().message << "\n";
    return 2;
  }
  c.client.emplace(std::move(*client));

  if (status->parsed()) return cmd_status(c);
  if (calibrate->parsed()) return cmd_calibrate(c);
  if (sessions->parsed()) return cmd_sessions(c);
  if (show->parsed()) return cmd_show(c);
  if (abort->parsed()) return cmd_action(c, "abort");
  if (resume->parsed()) return cmd_action(c, "resume");
  if (confirm->parsed()) return cmd_action(c, "confirm");
  if (result->parsed()) return cmd_result(c);
  if (reset->parsed()) return cmd_reset(c);
  if (plans->parsed()) return cmd_plans(c);
  if (watch->parsed()) return cmd_watch(c);
  return 2;
}

}  // namespace calstand::standctl
