// standcal-history: `standcal history` (tools/standcal/cmd_history.cpp runs it): a DUT's
// calibrations from the lab database, oldest first (docs/lab-database.md).
//
// Exit codes: 0 success (also when no session matches), 1 the database cannot be reached or
// queried or a file cannot be written, 2 usage error.
#include <CLI/CLI.hpp>
#include <iostream>

#include "common/durable_file.hpp"
#include "lab/history.hpp"
#include "lab/pg_connection.hpp"
#include "tools/standcal/history/history_report.hpp"

using namespace calstand;

int main(int argc, char** argv) {
  CLI::App app{
      "standcal history: a DUT's calibrations from the lab database, each parameter with its "
      "1 sigma, oldest first"};
  app.name("standcal history");
  std::string dsn, svg_path;
  lab::HistoryFilter filter;
  bool json = false;
  int timeout_s = 10;
  app.add_option("--db", dsn,
                 "the lab database, postgresql://USER@HOST:PORT/DATABASE (password from "
                 "PGPASSFILE or ~/.pgpass)")
      ->required();
  app.add_option("--dut", filter.dut, "only this DUT serial");
  app.add_option("--station", filter.station, "only this station");
  app.add_option("--since", filter.since, "only sessions started at or after DATE (2026-03-01)");
  app.add_flag("--json", json,
               "print {\"sessions\": [{id, station, dut, plan, outcome, started, ended, "
               "accelerometer, gyroscope}, ...]}");
  app.add_option("--svg", svg_path, "write the drift plot (bias, scale error, nonorthogonality)");
  app.add_option("--timeout", timeout_s, "seconds for the connect and for the query (default 10)")
      ->check(CLI::Range(1, 600));
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  if (auto ok = lab::check_dsn(dsn); !ok) {
    std::cerr << "standcal history: --db: " << ok.error().message << "\n";
    return 1;
  }
  lab::PgOptions options;
  options.dsn = dsn;
  options.connect_timeout_s = timeout_s;
  options.statement_timeout_ms = timeout_s * 1000;
  options.application_name = "standcal history";
  auto db = lab::PgConnection::connect(options);
  if (!db) {
    std::cerr << "standcal history: " << db.error().message << "\n";
    return 1;
  }
  auto sessions = lab::query_history(*db, filter);
  if (!sessions) {
    std::cerr << "standcal history: " << sessions.error().message << "\n";
    return 1;
  }
  if (!svg_path.empty()) {
    const std::string title =
        "calibration history" + (filter.dut.empty() ? std::string() : " of " + filter.dut);
    if (auto ok = write_file_durably(svg_path, standcal::history_svg(*sessions, title)); !ok) {
      std::cerr << "standcal history: " << ok.error().message << "\n";
      return 1;
    }
  }
  if (json)
    std::cout << standcal::history_json(*sessions).dump(2) << "\n";
  else
    std::cout << standcal::history_text(*sessions);
  return 0;
}
