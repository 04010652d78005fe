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

// One line on the session's live accelerometer estimate (the `live` object of the session
// view), "" when there is none. With [stop_early] targets: the worst sigma against its target,
//   `live: 10 steps, worst σ bias.z 1.3e-03 / target 1e-03 (×1.3)` (`…, targets met`);
// without: the largest sigma of each group,
//   `live: 12 steps, σ bias ≤ 3.1e-04 m/s², scale_error ≤ 4e-05, nonorthogonality ≤ 6.2e-05`.
std::string live_summary(const nlohmann::json& live);
// The rows of `standctl show`'s live table: parameter, estimate, sigma, target ("" if none).
std::vector<std::vector<std::string>> live_rows(const nlohmann::json& live);

}  // namespace calstand::standctl
