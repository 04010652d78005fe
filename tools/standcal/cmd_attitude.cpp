// standcal attitude --config standd.toml [--json] AXIS=DEG …: the body attitude for those
// stand angles through the stand's kinematic chain (docs/stand.md): the paper's quaternion
// (qw, qx, qy, qz) and A (ENU → body), every number named and in full double precision (17
// significant digits); --json gives the same as one JSON object.
#include <cstdio>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>

#include "config/load_config.hpp"
#include "config/make_stand_chain.hpp"
#include "tools/standcal/commands.hpp"

namespace calstand::standcal {

namespace {

constexpr const char* kBodyAxes[3] = {"x_body", "y_body", "z_body"};

void print_text(const calibration::StandChain& chain, const std::vector<double>& angles_deg,
                const calibration::Quaternion& q, const Eigen::Matrix3d& A) {
  const std::vector<std::string> names = chain.axis_names();
  std::printf("stand angles (deg):");
  for (std::size_t i = 0; i < angles_deg.size(); ++i)
    std::printf("%s %s = %.17g", i ? "," : "", names[i].c_str(), angles_deg[i]);
  std::printf("\nquaternion (ENU to body, scalar first, qw >= 0; dimensionless):\n");
  std::printf("  qw = %.17g\n  qx = %.17g\n  qy = %.17g\n  qz = %.17g\n", q.a, q.b, q.c, q.d);
  std::printf(
      "direction cosine matrix A (ENU to body, v_body = A v_ENU; dimensionless;\n"
      "  row i = body axis i in East, North, Up components):\n"
      "          %-24s  %-24s  %s\n",
      "East", "North", "Up");
  for (int r = 0; r < 3; ++r)
    std::printf("  %s  %-24.17g  %-24.17g  %.17g\n", kBodyAxes[r], A(r, 0), A(r, 1), A(r, 2));
}

void print_json(const calibration::StandChain& chain, const std::vector<double>& angles_deg,
                const calibration::Quaternion& q, const Eigen::Matrix3d& A) {
  const std::vector<std::string> names = chain.axis_names();
  nlohmann::json angles = nlohmann::json::object();
  for (std::size_t i = 0; i < angles_deg.size(); ++i) angles[names[i]] = angles_deg[i];
  nlohmann::json dcm = nlohmann::json::array();
  for (int r = 0; r < 3; ++r) dcm.push_back({A(r, 0), A(r, 1), A(r, 2)});
  const nlohmann::json doc = {
      {"angles_deg", angles},
      {"quaternion", {{"qw", q.a}, {"qx", q.b}, {"qy", q.c}, {"qz", q.d}}},
      {"dcm_enu_to_body", dcm},
      {"convention",
       "v_body = dcm_enu_to_body · v_ENU (rows: body x, y, z; columns: East, North, Up); "
       "quaternion scalar first with qw >= 0, the same rotation"}};
  std::printf("%s\n", doc.dump(2).c_str());
}

}  // namespace

void add_attitude_command(CLI::App& app, int& exit_code) {
  struct Args {
    std::string config;
    std::vector<std::string> angles;
    bool json = false;
  };
  auto args = std::make_shared<Args>();
  auto* cmd = app.add_subcommand("attitude", "body attitude for stand angles: AXIS=DEG …");
  cmd->add_option("--config", args->config, "standd.toml of the stand")->required();
  cmd->add_flag("--json", args->json, "print one JSON object instead of the labelled text");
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
    if (args->json)
      print_json(chain, angles, q, A);
    else
      print_text(chain, angles, q, A);
    exit_code = 0;
  });
}

}  // namespace calstand::standcal
