#pragma once
// The live progress of `standctl calibrate --wait` from the session's events (SSE data is the
// session view: state, step, steps, eta_s, prompt, error). On a terminal one line is redrawn
// in place: `[######------------]  3/24  settling  ETA 2m13s`; otherwise (a log, a pipe) a
// plain line is printed whenever it changes: `session s-1: step 3/24 settling, ETA 2m13s`.

#include <nlohmann/json.hpp>
#include <string>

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

}  // namespace calstand::standctl
