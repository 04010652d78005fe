#pragma once
// The calibrations of the lab database over time, for `standcal history`: the finished
// sessions that match a filter, oldest first, each with its result's triads.

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "common/result.hpp"
#include "lab/pg_connection.hpp"

namespace calstand::lab {

struct HistoryFilter {
  std::string dut;      // "" = every DUT
  std::string station;  // "" = every station
  std::string since;    // a date or time PostgreSQL reads ("2026-03-01"); "" = all
};

struct HistoryEntry {
  std::string id, station, dut, plan, outcome;
  std::string started, ended;  // ISO 8601 UTC, "" when unknown
  nlohmann::json result;       // result.json, null when the session has none
};

Result<std::vector<HistoryEntry>> query_history(PgConnection& db, const HistoryFilter& filter);

}  // namespace calstand::lab
