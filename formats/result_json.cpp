#include "formats/result_json.hpp"

namespace calstand::formats {

namespace {

using nlohmann::json;

json entry(const calibration::Vector9d& v, const calibration::TriadEstimate& t, int i) {
  return t.estimated[i] ? json(v(i)) : json(nullptr);
}

// {"bias": [3], "scale_error": [3], "nonorthogonality": {"xy","xz","yz"}} of θ-ordered v.
void put_parameters(json& out, const calibration::Vector9d& v,
                    const calibration::TriadEstimate& t) {
  out["bias"] = json::array({entry(v, t, 0), entry(v, t, 1), entry(v, t, 2)});
  out["scale_error"] = json::array({entry(v, t, 3), entry(v, t, 4), entry(v, t, 5)});
  out["nonorthogonality"] = {
      {"xy", entry(v, t, 6)}, {"xz", entry(v, t, 7)}, {"yz", entry(v, t, 8)}};
}

json matrix_json(const Eigen::Matrix3d& m) {
  json rows = json::array();
  for (int r = 0; r < 3; ++r) rows.push_back(json::array({m(r, 0), m(r, 1), m(r, 2)}));
  return rows;
}

}  // namespace

const char* method_name(calibration::Method method) {
  switch (method) {
    case calibration::Method::linear:
      return "linear";
    case calibration::Method::nonlinear:
      return "nonlinear";
    case calibration::Method::vector:
      return "vector";
  }
  return "?";
}

const char* angles_name(calibration::AttitudeSource angles) {
  return angles == calibration::AttitudeSource::encoder ? "encoder" : "commanded";
}

json triad_to_json(const calibration::TriadEstimate& t) {
  if (!t.identifiable) return {{"identifiable", false}, {"reason", t.reason}};
  json out = json::object();
  put_parameters(out, t.theta, t);
  json sigma = json::object();
  put_parameters(sigma, t.sigma, t);
  out["sigma"] = sigma;
  const Eigen::Vector3d& cb = t.compensation_bias;
  out["compensation"] = {{"matrix", matrix_json(t.compensation_matrix)},
                         {"bias", json::array({cb.x(), cb.y(), cb.z()})}};
  if (t.misalignment) out["misalignment"] = matrix_json(*t.misalignment);
  out["residual_rms"] = t.residual_rms;
  out["rank"] = t.rank;
  out["condition_number"] = t.condition_number;
  out["unobservable"] = t.unobservable;
  out["rows"] = t.rows;
  out["outlier_rows"] = t.outlier_rows;
  out["sigma_from_residuals"] = t.sigma_from_residuals;
  return out;
}

json to_json(const calibration::CalibrationResult& r) {
  json out = json::object();
  out["method"] = method_name(r.method);
  out["angles"] = angles_name(r.angles);
  out["site"] = {{"latitude_deg", r.latitude_known ? json(r.latitude_deg) : json(nullptr)},
                 {"gravity_mps2", r.gravity_mps2}};
  out["accelerometer"] = triad_to_json(r.accelerometer);
  out["gyroscope"] = triad_to_json(r.gyroscope);
  return out;
}

}  // namespace calstand::formats
