// standcal: the offline calibration tool (README.md). No hardware, no daemon.
#include <exception>
#include <iostream>

#include "common/located_error.hpp"
#include "common/version.hpp"
#include "tools/standcal/commands.hpp"

int main(int argc, char** argv) {
  CLI::App app{"standcal: offline IMU calibration on a rotary stand"};
  app.require_subcommand(1);
  app.set_version_flag("--version", calstand::version_line("standcal"));
  int exit_code = 0;
  calstand::standcal::add_solve_command(app, exit_code);
  calstand::standcal::add_plan_check_command(app, exit_code);
  calstand::standcal::add_plan_design_command(app, exit_code);
  calstand::standcal::add_sensitivity_command(app, exit_code);
  calstand::standcal::add_attitude_command(app, exit_code);
  calstand::standcal::add_allan_command(app, exit_code);
  calstand::standcal::add_history_command(app, exit_code);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
  } catch (const calstand::LocatedError& e) {
    std::cerr << "standcal: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "standcal: " << e.what() << "\n";
    return 1;
  }
  return exit_code;
}
