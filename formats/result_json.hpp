#pragma once
// result.json (docs/formats.md) from the calibration core's result. Units SI (m/s², rad/s, rad,
// dimensionless). Parameters that the positions cannot resolve (estimated[i] == false) and
// their sigma are null; a triad that cannot be solved at all is
// {"identifiable": false, "reason": "…"}. Besides docs/formats.md's keys each triad carries
// "rows" (rows used), "outlier_rows" (position indices whose residual does not fit) and
// "sigma_from_residuals" (true when no per-step noise was given); "misalignment" (full M)
// only for the vector method. The daemon adds "variants" on top of to_json's document.

#include <nlohmann/json.hpp>

#include "calibration/triad_estimate.hpp"

namespace calstand::formats {

nlohmann::json to_json(const calibration::CalibrationResult& result);
nlohmann::json triad_to_json(const calibration::TriadEstimate& triad);

const char* method_name(calibration::Method method);          // "linear" | "nonlinear" | "vector"
const char* angles_name(calibration::AttitudeSource angles);  // "encoder" | "commanded"

}  // namespace calstand::formats
