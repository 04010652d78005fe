// Placeholder until its issue lands: registers the subcommand so the tool links.
#include <iostream>

#include "tools/standcal/commands.hpp"

namespace calstand::standcal {

void add_sensitivity_command(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand("sensitivity", "not built yet");
  cmd->allow_extras();
  cmd->callback([&exit_code] {
    std::cerr << "standcal sensitivity: not built yet\n";
    exit_code = 2;
  });
}

}  // namespace calstand::standcal
