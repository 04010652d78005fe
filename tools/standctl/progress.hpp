#pragma once
// The live progress of `standctl calibrate --wait` from the session's events (SSE data is the
// session view: state, step, steps, eta_s, prompt, error). On a terminal one line is redrawn
// in place: `[######------------]  3/24  settling  ETA 2m13s`; otherwise (a log, a pipe) a
// plain line is printed whenever it changes: `session s-1: step 3/24 settling, ETA 2m13s`.

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace calstand::standctl {

struct Progress {
  std::string state;
  long step = 0;
  long steps = 0;
  double eta_s = -1;
  std::string prompt;
  std::string error;
};

Progress progress_from_json(const nlohmann::json& session);
std::string progress_bar(const Progress& p, int width = 30);
std::string progress_line(const std::string& id, const Progress& p);

// The lines on the session's live estimates (the `live` object of the session view), "" when
// there is none; a second line, after '\n', for the gyroscope. Accelerometer, with
// [stop_early] targets: the worst sigma against its target,
//   `live: 10 steps, worst σ bias.z 1.3e-03 / target 1e-03 (×1.3)` (`…, targets met`);
// without: the largest sigma of each group,
//   `live: 12 steps, σ bias ≤ 3.1e-04 m/s², scale_error ≤ 40 ppm, nonorthogonality ≤ 62 µrad`;
// gyroscope (the re-solve of the rate steps so far, session/live_estimate.hpp):
//   `live gyroscope: 8 rate steps, σ bias ≤ 2e-05 rad/s, scale_error ≤ 90 ppm, …`.
std::string live_summary(const nlohmann::json& live);
// The rows of `standctl show`'s live table: parameter (triad.name), estimate, sigma (with
// units: m/s², rad/s, ppm, µrad), accelerometer target ("" if none, "… ok" when met).
std::vector<std::vector<std::string>> live_rows(const nlohmann::json& live);

// The live lines of `calibrate --wait`, each printed only when it changed: a rate step leaves
// the accelerometer line as it was, so it is not repeated. changed() returns the lines
// (joined by '\n') that differ from the last ones it returned, "" when none does.
class LiveLinePrinter {
 public:
  std::string changed(const nlohmann::json& live);

 private:
  std::string last_[2];  // accelerometer, gyroscope
};

}  // namespace calstand::standctl
