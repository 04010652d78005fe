#pragma once
// What `standcal history` prints from the lab database's sessions (lab/history.hpp): the
// JSON document, the text table (each parameter with its 1σ) and the SVG drift plot. Pure:
// values in, text out; main.cpp does the query and the files.
//
// JSON: {"sessions": [{"id", "station", "dut", "plan", "outcome", "started", "ended",
// "accelerometer", "gyroscope"}, …]}, oldest first; a triad is {bias, scale_error,
// nonorthogonality, sigma} as in result.json (docs/formats.md), the result's
// {"identifiable": false, "reason"} when it was not solved, null when the session has no
// result (failed, aborted).

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "lab/history.hpp"

namespace calstand::standcal {

nlohmann::json history_json(const std::vector<lab::HistoryEntry>& sessions);
std::string history_text(const std::vector<lab::HistoryEntry>& sessions);
// Panels of bias, scale error and nonorthogonality per triad against the session's start
// (days since the first), each component a line with its ±1σ band.
std::string history_svg(const std::vector<lab::HistoryEntry>& sessions, const std::string& title);

// Days since 1970 of "YYYY-MM-DDTHH:MM:SSZ"; NaN when it is not that.
double days_since_epoch(const std::string& s);

}  // namespace calstand::standcal
