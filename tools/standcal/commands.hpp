#pragma once
// standcal's subcommands, one file each (cmd_<name>.cpp). Each adds itself to the CLI11 app;
// its callback stores the process exit code in `exit_code` (README.md: 0 success, 1 bad input,
// 3 not fully observable for plan-check). A LocatedError escaping a callback becomes exit 1
// with its one-line message on stderr; a CLI11 parse error exit 2.

#include <CLI/CLI.hpp>

namespace calstand::standcal {

void add_solve_command(CLI::App& app, int& exit_code);
void add_plan_check_command(CLI::App& app, int& exit_code);
void add_plan_design_command(CLI::App& app, int& exit_code);
void add_sensitivity_command(CLI::App& app, int& exit_code);
void add_attitude_command(CLI::App& app, int& exit_code);
void add_allan_command(CLI::App& app, int& exit_code);
void add_history_command(CLI::App& app, int& exit_code);  // runs standcal-history

}  // namespace calstand::standcal
