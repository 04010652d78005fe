#include "lab/history.hpp"

namespace calstand::lab {

namespace {

// Times as ISO 8601 UTC with a Z, whatever the server's TimeZone says.
constexpr const char* kQuery = R"sql(
SELECT id, coalesce(station, ''), coalesce(dut, ''), coalesce(plan, ''), coalesce(outcome, ''),
       coalesce(to_char(started AT TIME ZONE 'UTC', 'YYYY-MM-DD"T"HH24:MI:SS"Z"'), ''),
       coalesce(to_char(ended AT TIME ZONE 'UTC', 'YYYY-MM-DD"T"HH24:MI:SS"Z"'), ''),
       coalesce(result::text, 'null')
FROM calstand_sessions
WHERE ($1 = '' OR dut = $1) AND ($2 = '' OR station = $2)
  AND ($3 = '' OR started >= nullif($3, '')::timestamptz)
ORDER BY started NULLS FIRST, id;
)sql";

}  // namespace

Result<std::vector<HistoryEntry>> query_history(PgConnection& db, const HistoryFilter& f) {
  auto r = db.exec(kQuery, {f.dut.c_str(), f.station.c_str(), f.since.c_str()});
  if (!r) return r.error();
  std::vector<HistoryEntry> out;
  PGresult* res = r->get();
  for (int i = 0; i < PQntuples(res); ++i) {
    HistoryEntry e;
    e.id = PQgetvalue(res, i, 0);
    e.station = PQgetvalue(res, i, 1);
    e.dut = PQgetvalue(res, i, 2);
    e.plan = PQgetvalue(res, i, 3);
    e.outcome = PQgetvalue(res, i, 4);
    e.started = PQgetvalue(res, i, 5);
    e.ended = PQgetvalue(res, i, 6);
    e.result = nlohmann::json::parse(PQgetvalue(res, i, 7), nullptr, false);
    if (e.result.is_discarded()) e.result = nullptr;
    out.push_back(std::move(e));
  }
  return out;
}

}  // namespace calstand::lab
