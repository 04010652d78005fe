#include "common/safe_text.hpp"
#include "tools/standctl/sanitize.hpp"
#include "tools/standctl/subcommands.hpp"
#include "tools/standctl/text_table.hpp"

namespace calstand::standctl {

using nlohmann::json;

int cmd_status(Ctx& c) {
  int code = 0;
  // 503 from /v1/health is an answer: the stand is degraded, and status says why.
  auto health = c.client->request("GET", "/v1/health");
  if (!health) return fail(c, health.error().message);
  if (health->status >= 400 && health->status != 503)
    return fail(c, "GET /v1/health: " + error_text(*health));
  const auto stand = call(c, "GET", "/v1/stand", code);
  if (!stand) return code;
  const json h = parse_body(c, *health);
  const json s = parse_body(c, *stand);
  if (c.o.json) {
    c.out << terminal_safe_dump(json{{"health", h}, {"stand", s}}, 2) << "\n";
    return 0;
  }
  c.out << "standd " << cell(h, "version") << " at " << c.client->address() << ", station "
        << cell(h, "station") << ", " << (h.value("busy", false) ? "busy" : "idle") << ", "
        << cell(h, "status") << "\n";
  for (const auto& p : h.value("problems", json::array()))
    if (p.is_string()) c.out << "  problem: " << p.get<std::string>() << "\n";
  const json table = s.value("table", json::object());
  c.out << "table: " << (table.value("connected", false) ? "connected" : "not connected");
  if (const auto e = cell(table, "error"); e != "-") c.out << " (" << e << ")";
  c.out << ", Modbus errors " << cell(table, "modbus_errors") << "\n";
  TextTable axes(
      {"AXIS", "ENCODER_DEG", "IN_POSITION", "FAULT", "INTERLOCK_OK", "MIN_DEG", "MAX_DEG"});
  if (table.contains("axes") && table["axes"].is_object()) {
    for (const auto& [name, a] : table["axes"].items()) {
      axes.add({name, cell(a, "encoder_deg"), cell(a, "in_position"), cell(a, "fault"),
                cell(a, "interlock_ok"), cell(a, "min_deg"), cell(a, "max_deg")});
    }
  }
  if (!axes.empty()) c.out << axes.str();
  const json imu = s.value("imu", json::object());
  c.out << "imu: " << cell(imu, "source") << ", " << cell(imu, "rate_hz") << " Hz, frames "
        << cell(imu, "frames") << ", samples " << cell(imu, "samples") << ", errors "
        << cell(imu, "errors") << ", lost " << cell(imu, "lost");
  if (imu.contains("last_sample_age_s") && imu["last_sample_age_s"].is_number()) {
    c.out << ", last sample " << format_number(imu["last_sample_age_s"].get<double>()) << " s ago";
  }
  c.out << "\n";
  if (const auto e = cell(imu, "last_error"); e != "-") c.out << "imu last error: " << e << "\n";
  return 0;
}

}  // namespace calstand::standctl
