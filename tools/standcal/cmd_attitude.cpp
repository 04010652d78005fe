// standcal attitude --config standd.toml AXIS=DEG … (SPEC §4): the body attitude for those
// stand angles through the stand's kinematic chain (docs/stand.md). First line the paper's
// quaternion "qw qx qy qz", then A (ENU → body) one row a line, in full double precision.
#include <cstdio>
#include <iostream>
#include <map>

#include "config/load_config.hpp"
#include "config/make_stand_chain.hpp"
#include "tools/standcal/commands.hpp"

namespace calstand::standcal {

void add_attitude_command(CLI::App& app, int& exit_code) {
  struct Args {
    std::string config;
    std::vector<std::string> angles;
  };
  auto args = std::make_shared<Args>();
  auto* cmd = app.add_subcommand("attitude", "body attitude for stand angles: AXIS=DEG …");
  cmd->add_option("--config", args->config, "standd.toml of the stand")->required();
  cmd->add_option("angles", args->angles, "one AXIS=DEG for every stand axis")->required();
  cmd->callback([args, &exit_code] {
    const config::StandConfig stand = config::load_stand_config(args->config);
    const calibration::StandChain chain = config::make_stand_chain(stand);
    std::map<std::string, double> given;
    for (const std::string& a : args->angles) {
      const auto eq = a.find('=');
      const std::string name = a.substr(0, eq);
      double deg = 0.0;
      size_t used = 0;
      bool ok = eq != std::string::npos && eq > 0;
      if (ok) {
        try {
          deg = std::stod(a.substr(eq + 1), &used);
        } catch (const std::exception&) {
          ok = false;
        }
        ok = ok && used == a.size() - eq - 1 && std::isfinite(deg);
      }
      if (!ok) {
        std::cerr << "standcal attitude: \"" << a << "\": expected AXIS=DEG, like inner=90\n";
        exit_code = 2;
        return;
      }
      if (chain.axis_index(name) < 0) {
        std::cerr << "standcal attitude: " << args->config << " has no axis \"" << name << "\"\n";
        exit_code = 2;
        return;
      }
      if (!given.emplace(name, deg).second) {
        std::cerr << "standcal attitude: axis \"" << name << "\" given twice\n";
        exit_code = 2;
        return;
      }
    }
    std::vector<double> angles;
    for (const std::string& name : chain.axis_names()) {
      auto it = given.find(name);
      if (it == given.end()) {
        std::cerr << "standcal attitude: the angle of axis \"" << name << "\" is missing\n";
        exit_code = 2;
        return;
      }
      angles.push_back(it->second);
    }
    const Eigen::Matrix3d A = chain.dcm(angles);
    const calibration::Quaternion q = calibration::quaternion_from_dcm(A);
    std::printf("%.17g %.17g %.17g %.17g\n", q.a, q.b, q.c, q.d);
    for (int r = 0; r < 3; ++r) std::printf("%.17g %.17g %.17g\n", A(r, 0), A(r, 1), A(r, 2));
    exit_code = 0;
  });
}

}  // namespace calstand::standcal
