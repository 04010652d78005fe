#include "lab/session_upsert.hpp"

namespace calstand::lab {

namespace {

constexpr const char* kSession = R"sql(
INSERT INTO calstand_sessions (id, station, dut, plan, label, outcome, state, started, ended,
                               software_version, config_hash, result, record)
SELECT m->>'id', m->>'station', m->>'dut', m->>'plan', m->>'label', m->>'outcome', m->>'state',
       (m->>'started')::timestamptz, (m->>'ended')::timestamptz, m->>'software_version',
       m->>'config_hash', nullif(m->'result', 'null'::jsonb), nullif(m->'record', 'null'::jsonb)
FROM (SELECT $1::jsonb AS m) AS message
ON CONFLICT (id) DO UPDATE SET
  station = excluded.station, dut = excluded.dut, plan = excluded.plan, label = excluded.label,
  outcome = excluded.outcome, state = excluded.state, started = excluded.started,
  ended = excluded.ended, software_version = excluded.software_version,
  config_hash = excluded.config_hash, result = excluded.result, record = excluded.record;
)sql";

constexpr const char* kDeletePositions =
    "DELETE FROM calstand_positions WHERE session_id = $1::jsonb->>'id';";

constexpr const char* kPositions = R"sql(
INSERT INTO calstand_positions (session_id, "index", kind, t_start_s, t_end_s, samples, cmd_deg,
  enc_deg, qw, qx, qy, qz, acc_x_mps2, acc_y_mps2, acc_z_mps2, gyro_x_radps, gyro_y_radps,
  gyro_z_radps, acc_std_x_mps2, acc_std_y_mps2, acc_std_z_mps2, gyro_std_x_radps,
  gyro_std_y_radps, gyro_std_z_radps, rate_x_radps, rate_y_radps, rate_z_radps)
SELECT $1::jsonb->>'id', p.*
FROM jsonb_to_recordset(coalesce($1::jsonb->'positions', '[]'::jsonb)) AS p(
  "index" integer, kind text, t_start_s double precision, t_end_s double precision,
  samples integer, cmd_deg jsonb, enc_deg jsonb, qw double precision, qx double precision,
  qy double precision, qz double precision, acc_x_mps2 double precision,
  acc_y_mps2 double precision, acc_z_mps2 double precision, gyro_x_radps double precision,
  gyro_y_radps double precision, gyro_z_radps double precision,
  acc_std_x_mps2 double precision, acc_std_y_mps2 double precision,
  acc_std_z_mps2 double precision, gyro_std_x_radps double precision,
  gyro_std_y_radps double precision, gyro_std_z_radps double precision,
  rate_x_radps double precision, rate_y_radps double precision, rate_z_radps double precision);
)sql";

}  // namespace

Result<void> upsert_session(PgConnection& db, const std::string& message_json) {
  const std::vector<const char*> param = {message_json.c_str()};
  if (auto ok = db.exec("BEGIN;"); !ok) return ok.error();
  for (const char* sql : {kSession, kDeletePositions, kPositions}) {
    if (auto ok = db.exec(sql, param); !ok) {
      (void)db.exec("ROLLBACK;");
      return ok.error();
    }
  }
  if (auto ok = db.exec("COMMIT;"); !ok) return ok.error();
  return success();
}

}  // namespace calstand::lab
