#pragma once
// The text of `standctl result` from a result.json (docs/formats.md; the strings already
// terminal-safe): a header line, a table of each calibrated triad's nine parameters with units,
// one line for a triad the session did not calibrate, and per triad its rank, condition
// number, residual and each unobservable combination on a line of its own.
//
// Units: the file is SI; the table shows biases in the file's m/s² (accelerometer) and rad/s
// (gyroscope), scale errors in ppm and non-orthogonality pairs in µrad (the file's
// dimensionless values × 1e6: p_jk is a sum of two small angles). `--json` prints the file.

#include <nlohmann/json.hpp>
#include <string>

namespace calstand::standctl {

std::string result_text(const std::string& id, const nlohmann::json& doc);

// A triad block that carries no calibration: missing, not identifiable, or with none of its
// nine parameters resolved (a plan that does not calibrate it). "" when it is calibrated,
// else the one line that stands for it, e.g. "gyroscope: not calibrated (no rate steps)".
std::string absent_triad_line(const std::string& triad, const nlohmann::json& block);

}  // namespace calstand::standctl
