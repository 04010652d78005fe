// sim_stand: the simulated table and IMU (docs/simulator.md), the "gpsfake" of calstand. It serves
// the [table] register map over Modbus and emits the [imu] stream from the truth model in [sim].
// See docs/simulator.md.

#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <string>

#include "common/located_error.hpp"
#include "common/version.hpp"
#include "config/load_config.hpp"
#include "sim_stand/sim_config.hpp"
#include "sim_stand/simulator.hpp"
#include "sim_stand/truth.hpp"

int main(int argc, char** argv) {
  using namespace calstand;
  CLI::App app{"sim_stand: a simulated rotary table and IMU with a known truth"};
  app.set_version_flag("--version", version_line("sim_stand"));
  std::string config_path;
  bool print_truth = false;
  bool no_links = false;
  uint64_t seed = 0;
  int port = -1;
  double duration_s = 0.0;
  app.add_option("--config", config_path, "standd.toml with a [sim] section")->required();
  auto* seed_opt = app.add_option("--seed", seed, "override [sim] seed");
  app.add_option("--port", port, "Modbus TCP port (0: any free one, printed)")
      ->check(CLI::Range(0, 65535));
  app.add_flag("--print-truth", print_truth, "print the truth as JSON and exit");
  app.add_flag("--no-links", no_links, "do not symlink the configured device paths");
  app.add_option("--duration", duration_s, "exit after this many seconds")
      ->check(CLI::NonNegativeNumber);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }

  try {
    const config::StandConfig stand = config::load_stand_config(config_path);
    sim::SimConfig sim = sim::load_sim_config(config_path);
    if (*seed_opt) sim.seed = seed;
    if (print_truth) {
      std::printf("%s\n", sim::truth_json(stand, sim).dump(2).c_str());
      return 0;
    }
    sim::RunOptions opt;
    if (port >= 0) opt.port = port;
    opt.links = !no_links;
    opt.duration_s = duration_s;
    return sim::run_simulator(stand, sim, opt);
  } catch (const LocatedError& e) {
    std::fprintf(stderr, "sim_stand: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sim_stand: %s\n", e.what());
    return 1;
  }
}
