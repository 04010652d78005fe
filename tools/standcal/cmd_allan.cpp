// Placeholder until its issue lands: registers the subcommand so the tool links.
#include <iostream>

#include "tools/standcal/commands.hpp"

namespace calstand::standcal {

void add_allan_command(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand("allan", "not built yet");
  cmd->allow_extras();
  cmd->callback([&exit_code] {
    std::cerr << "standcal allan: not built yet\n";
    exit_code = 2;
  });
}

}  // namespace calstand::standcal
