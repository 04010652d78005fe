#include "config/axis_encoding.hpp"

#include <cmath>
#include <string>

#include "common/format_number.hpp"
#include "protocol/register_codec.hpp"

namespace calstand::config {

namespace {

void check_value(TomlTable& t, std::string_view key, double value, const char* unit,
                 const protocol::RegisterSpec& reg, const char* role) {
  const auto encoded = protocol::encode_register_value(value, reg);
  if (encoded) return;
  t.fail(key, message_number(value) + unit + " does not fit the " + role + " register (" +
                  protocol::to_string(reg.type) + " at scale " + message_number(reg.scale) +
                  "): " + encoded.error().message);
}

}  // namespace

void check_axis_encoding(TomlTable& t, const TableAxis& a) {
  if (!std::isfinite(a.max_rate_dps)) t.fail("max_rate_dps", "must be a finite rate");
  // The angles the registers must carry: a single-turn encoder (and its target, written
  // within the same turn) one turn; a continuous multi-turn axis at least a turn either way
  // (it goes to the nearest equivalent of a target); a limited axis its soft limits.
  if (a.encoder_modulo_deg) {
    const double top = std::nextafter(*a.encoder_modulo_deg, 0.0);
    for (double v : {0.0, top}) {
      check_value(t, "encoder", v, "°", a.target, "target");
      check_value(t, "encoder", v, "°", a.encoder, "encoder");
    }
  } else if (a.continuous) {
    for (double v : {-360.0, 360.0}) {
      check_value(t, "continuous", v, "°", a.target, "target");
      check_value(t, "continuous", v, "°", a.encoder, "encoder");
    }
  } else {
    if (!std::isfinite(a.min_deg)) t.fail("min_deg", "must be a finite angle");
    if (!std::isfinite(a.max_deg)) t.fail("max_deg", "must be a finite angle");
    for (const auto& [key, value] :
         {std::pair<std::string_view, double>{"min_deg", a.min_deg}, {"max_deg", a.max_deg}}) {
      check_value(t, key, value, "°", a.target, "target");
      check_value(t, key, value, "°", a.encoder, "encoder");
    }
  }
  if (a.rate) {
    check_value(t, "max_rate_dps", a.max_rate_dps, "°/s", *a.rate, "rate");
    check_value(t, "max_rate_dps", -a.max_rate_dps, "°/s", *a.rate, "rate");
  }
}

}  // namespace calstand::config
