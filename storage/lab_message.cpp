#include "storage/lab_message.hpp"

#include <exception>

#include "formats/positions_csv.hpp"
#include "storage/session_dir.hpp"

namespace calstand::daemon {

namespace {

nlohmann::json text_or_null(const std::string& s) {
  return s.empty() ? nlohmann::json() : nlohmann::json(s);
}

nlohmann::json read_json(const SessionDir& dir, const std::string& name) {
  auto text = dir.read(name);
  if (!text) return nullptr;
  nlohmann::json doc = nlohmann::json::parse(*text, nullptr, /*allow_exceptions=*/false);
  return doc.is_discarded() ? nlohmann::json() : doc;
}

void put_vector(nlohmann::json& row, const char* prefix, const char* unit, const Eigen::Vector3d& v,
                bool present) {
  static const char* kAxes[] = {"x", "y", "z"};
  for (int i = 0; i < 3; ++i)
    row[std::string(prefix) + kAxes[i] + unit] = present ? nlohmann::json(v[i]) : nullptr;
}

nlohmann::json position_json(const calibration::Position& p) {
  nlohmann::json r;
  r["index"] = p.index;
  r["kind"] = p.kind == calibration::StepKind::rate_step ? "rate" : "static";
  r["t_start_s"] = p.t_start_s;
  r["t_end_s"] = p.t_end_s;
  r["samples"] = p.samples;
  r["cmd_deg"] = p.cmd_deg;
  r["enc_deg"] = p.enc_deg;
  r["qw"] = p.q_encoder.a;
  r["qx"] = p.q_encoder.b;
  r["qy"] = p.q_encoder.c;
  r["qz"] = p.q_encoder.d;
  put_vector(r, "acc_", "_mps2", p.acc_mean_mps2, p.has_acc);
  put_vector(r, "gyro_", "_radps", p.gyro_mean_radps, p.has_gyro);
  put_vector(r, "acc_std_", "_mps2", p.acc_std_mps2.value_or(Eigen::Vector3d::Zero()),
             p.acc_std_mps2.has_value());
  put_vector(r, "gyro_std_", "_radps", p.gyro_std_radps.value_or(Eigen::Vector3d::Zero()),
             p.gyro_std_radps.has_value());
  put_vector(r, "rate_", "_radps", p.rate_body_radps, true);
  return r;
}

nlohmann::json positions_json(const SessionDir& dir) {
  nlohmann::json out = nlohmann::json::array();
  if (!dir.exists("positions.csv")) return out;
  auto text = dir.read("positions.csv");
  if (!text) return out;
  try {
    for (const auto& p : formats::parse_positions_csv(*text, "positions.csv"))
      out.push_back(position_json(p));
  } catch (const std::exception&) {
    // Recovery marks such a session damaged; the lab still gets its row and result.
  }
  return out;
}

std::string outcome_of(const SessionRow& row, const nlohmann::json& record) {
  const nlohmann::json summary =
      nlohmann::json::parse(row.summary_json, nullptr, /*allow_exceptions=*/false);
  if (summary.is_object() && summary.value("outcome", nlohmann::json()).is_string())
    return summary["outcome"].get<std::string>();
  if (record.is_object() && record.value("outcome", nlohmann::json()).is_string())
    return record["outcome"].get<std::string>();
  switch (row.state) {
    case SessionState::aborted:
      return "aborted";
    case SessionState::failed:
      return "error";
    default:
      return "";
  }
}

}  // namespace

bool goes_to_lab(SessionState s) {
  return s == SessionState::done || s == SessionState::failed || s == SessionState::aborted;
}

nlohmann::json lab_message(const SessionRow& row, const std::string& session_dir,
                           const LabIdentity& who) {
  const SessionDir dir(session_dir);
  nlohmann::json record = read_json(dir, "record.json");
  nlohmann::json result = dir.exists("result.json") ? read_json(dir, "result.json") : nullptr;
  const std::string outcome = outcome_of(row, record);
  return {{"id", row.id},
          {"station", who.station},
          {"dut", row.dut},
          {"plan", row.plan_name},
          {"label", row.label},
          {"outcome", text_or_null(outcome)},
          {"state", std::string(to_string(row.state))},
          {"started", text_or_null(row.started_utc)},
          {"ended", text_or_null(row.ended_utc)},
          {"software_version", who.software_version},
          {"config_hash", who.config_sha256},
          {"result", std::move(result)},
          {"record", std::move(record)},
          {"positions", positions_json(dir)}};
}

}  // namespace calstand::daemon
