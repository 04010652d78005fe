#include "lab/lab_schema.hpp"

#include <algorithm>
#include <cstdlib>
#include <iterator>
#include <string>

namespace calstand::lab {

namespace {

// A new database is created at the current version in one go: the columns in the order
// docs/lab-database.md lists them.
constexpr const char* kCreate = R"sql(
CREATE TABLE calstand_sessions (
  id text PRIMARY KEY,
  station text,
  dut text,
  plan text,
  label text,
  outcome text,
  state text,
  started timestamptz,
  ended timestamptz,
  software_version text,
  config_hash text,
  result jsonb,
  record jsonb
);
CREATE TABLE calstand_positions (
  session_id text NOT NULL REFERENCES calstand_sessions (id) ON DELETE CASCADE,
  "index" integer NOT NULL,
  kind text,
  t_start_s double precision,
  t_end_s double precision,
  samples integer,
  cmd_deg jsonb,
  enc_deg jsonb,
  qw double precision, qx double precision, qy double precision, qz double precision,
  acc_x_mps2 double precision, acc_y_mps2 double precision, acc_z_mps2 double precision,
  gyro_x_radps double precision, gyro_y_radps double precision, gyro_z_radps double precision,
  acc_std_x_mps2 double precision, acc_std_y_mps2 double precision,
  acc_std_z_mps2 double precision,
  gyro_std_x_radps double precision, gyro_std_y_radps double precision,
  gyro_std_z_radps double precision,
  rate_x_radps double precision, rate_y_radps double precision, rate_z_radps double precision,
  PRIMARY KEY (session_id, "index")
);
CREATE INDEX calstand_sessions_dut_started ON calstand_sessions (dut, started);
CREATE INDEX calstand_sessions_station_started ON calstand_sessions (station, started);
)sql";

// kUpgrade[i] brings a database from version i + 1 to i + 2. Never edit one that has shipped;
// add the next and change kCreate to match.
constexpr const char* kUpgrade[] = {
    // 1 → 2: version 1 had neither software_version nor config_hash, nor the indexes.
    R"sql(
ALTER TABLE calstand_sessions ADD COLUMN software_version text;
ALTER TABLE calstand_sessions ADD COLUMN config_hash text;
CREATE INDEX calstand_sessions_dut_started ON calstand_sessions (dut, started);
CREATE INDEX calstand_sessions_station_started ON calstand_sessions (station, started);
)sql",
};
static_assert(std::size(kUpgrade) == kSchemaVersion - 1);

// Any number: the lock only has to be the same for every standd of the lab ("cals").
constexpr const char* kLock = "SELECT pg_advisory_xact_lock(1667329139);";

Result<int> current_version(PgConnection& db) {
  auto r = db.exec("SELECT coalesce(max(version), 0) FROM schema_version;");
  if (!r) return r.error();
  return std::atoi(PQgetvalue(r->get(), 0, 0));
}

Result<int> migrate_in_transaction(PgConnection& db) {
  for (const char* sql :
       {kLock, "CREATE TABLE IF NOT EXISTS schema_version (version integer NOT NULL);"})
    if (auto ok = db.exec(sql); !ok) return ok.error();
  auto version = current_version(db);
  if (!version) return version;
  if (*version > kSchemaVersion)
    return Error{"lab database schema version " + std::to_string(*version) +
                 " is newer than this standd's " + std::to_string(kSchemaVersion) +
                 ": nothing is written until standd is updated"};
  if (*version == 0) {
    if (auto ok = db.exec(kCreate); !ok)
      return Error{"lab database: creating the schema: " + ok.error().message};
  }
  for (int v = std::max(*version, 1); v < kSchemaVersion && *version != 0; ++v) {
    if (auto ok = db.exec(kUpgrade[v - 1]); !ok)
      return Error{"lab database schema " + std::to_string(v) + " → " + std::to_string(v + 1) +
                   ": " + ok.error().message};
  }
  if (*version < kSchemaVersion) {
    const std::string v = std::to_string(kSchemaVersion);
    for (const std::string& sql : {std::string("DELETE FROM schema_version;"),
                                   "INSERT INTO schema_version (version) VALUES (" + v + ");"})
      if (auto ok = db.exec(sql); !ok) return ok.error();
  }
  return kSchemaVersion;
}

}  // namespace

Result<int> migrate(PgConnection& db) {
  if (auto ok = db.exec("BEGIN;"); !ok) return ok.error();
  auto version = migrate_in_transaction(db);
  if (!version) {
    (void)db.exec("ROLLBACK;");
    return version;
  }
  if (auto ok = db.exec("COMMIT;"); !ok) return ok.error();
  return version;
}

}  // namespace calstand::lab
