#include "sim_stand/truth.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include "calibration/reference.hpp"

namespace calstand::sim {
namespace {

nlohmann::json vec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

nlohmann::json mat(const Eigen::Matrix3d& m) {
  nlohmann::json rows = nlohmann::json::array();
  for (int r = 0; r < 3; ++r) rows.push_back({m(r, 0), m(r, 1), m(r, 2)});
  return rows;
}

nlohmann::json pairs(double xy, double xz, double yz) {
  return {{"xy", xy}, {"xz", xz}, {"yz", yz}};
}

}  // namespace

Eigen::Matrix3d symmetric_factor(const Eigen::Matrix3d& misalignment) {
  const Eigen::Matrix3d F = Eigen::Matrix3d::Identity() + misalignment;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(F * F.transpose());
  return es.operatorSqrt();
}

nlohmann::json triad_truth_json(const TriadTruth& t) {
  const Eigen::Matrix3d& M = t.M;
  const Eigen::Matrix3d P = symmetric_factor(M);
  nlohmann::json j;
  j["bias"] = vec(t.B);
  j["scale_error"] = vec(M.diagonal());
  const Eigen::Vector3d p = t.nonorthogonality();
  j["nonorthogonality"] = pairs(p[0], p[1], p[2]);
  j["exact"] = {
      {"scale_error", vec(P.diagonal() - Eigen::Vector3d::Ones())},
      {"nonorthogonality", pairs(2 * P(0, 1), 2 * P(0, 2), 2 * P(1, 2))},
      {"compensation", {{"matrix", mat(P.inverse())}, {"bias", vec(t.B)}}},
  };
  j["misalignment"] = mat(M);
  j["noise"] = {{"white", t.white},
                {"bias_instability", t.bias_instability},
                {"bias_instability_tau_s", t.bias_instability_tau_s},
                {"random_walk", t.random_walk},
                {"quantization", t.quantization}};
  return j;
}

nlohmann::json truth_json(const config::StandConfig& stand, const SimConfig& sim) {
  nlohmann::json j;
  j["seed"] = sim.seed;
  j["site"] = {{"latitude_deg", stand.site.latitude_deg},
               {"gravity_mps2", calibration::site_gravity_mps2(stand.site)}};
  j["accelerometer"] = triad_truth_json(sim.accelerometer);
  j["gyroscope"] = triad_truth_json(sim.gyroscope);
  nlohmann::json axes = nlohmann::json::object();
  for (const config::TableAxis& a : stand.table.axes) {
    const AxisTruth* t = find_axis_truth(sim.table, a.name);
    axes[a.name] = {{"bias_arcsec", t ? t->bias_arcsec : 0.0},
                    {"random_arcsec", t ? t->random_arcsec : 0.0},
                    {"encoder_noise_arcsec", t ? t->encoder_noise_arcsec : 0.0}};
  }
  j["table"] = {{"axes", axes}};
  return j;
}

}  // namespace calstand::sim
