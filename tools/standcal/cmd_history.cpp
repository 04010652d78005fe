// standcal history --db DSN [--dut SERIAL] [--station NAME] [--since DATE] [--json] [--svg F]
// (docs/lab-database.md): a DUT's calibrations from the lab database.
//
// standcal is one static executable (docs/performance.md), and Debian's libpq cannot be linked
// statically (no static Kerberos and LDAP libraries). So this subcommand is a separate,
// ordinarily linked program, standcal-history (tools/standcal/history/), which standcal runs
// in its own place with the arguments as given: beside the standcal executable (a build tree),
// else in CALSTAND_LIBEXEC_DIR (the installed layout).
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include "tools/standcal/commands.hpp"

namespace calstand::standcal {

namespace {

std::string helper_path() {
  std::error_code ec;
  const auto self = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const auto beside = self.parent_path() / "standcal-history";
    if (std::filesystem::exists(beside, ec)) return beside.string();
  }
  return std::string(CALSTAND_LIBEXEC_DIR) + "/standcal-history";
}

}  // namespace

void add_history_command(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand(
      "history",
      "a DUT's calibrations from the lab database: --db DSN [--dut SERIAL] [--station NAME] "
      "[--since DATE] [--json] [--svg FILE] (standcal history --help for more)");
  // Every argument, --help included, belongs to standcal-history.
  cmd->prefix_command();
  cmd->set_help_flag();
  cmd->allow_extras();
  cmd->callback([cmd, &exit_code] {
    const std::string helper = helper_path();
    std::vector<std::string> args = {"standcal history"};
    args.reserve(cmd->remaining().size() + 1);
    for (const std::string& a : cmd->remaining()) args.push_back(a);
    std::vector<char*> argv;
    argv.reserve(args.size() + 1);
    for (std::string& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    ::execv(helper.c_str(), argv.data());
    std::cerr << "standcal: history: cannot run " << helper << ": " << std::strerror(errno) << "\n";
    exit_code = 1;
  });
}

}  // namespace calstand::standcal
