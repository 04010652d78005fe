#pragma once
// Whether an axis's registers can carry the angles and rates its config allows. A soft limit
// of ±40,000° on an int32 target register at scale 1e-5 needs raw values of ±4e9, which the
// register cannot hold: the config would load, plan-check would pass, and the first move
// beyond ±21,474° would fail at the table. So at config load, with the register codec standd
// uses to write them: a limited axis's min_deg and max_deg must be finite and encodable in
// the target and the encoder register; a single-turn encoder's axis one turn (0..modulo_deg);
// a continuous multi-turn axis ±360°; ±max_rate_dps in the rate register (when it has one).

#include "config/stand_config.hpp"
#include "config/toml_reader.hpp"

namespace calstand::config {

// LocatedError at the axis table `t`'s min_deg / max_deg / encoder / continuous / max_rate_dps
// line for the first value a register of axis `a` cannot encode.
void check_axis_encoding(TomlTable& t, const TableAxis& a);

}  // namespace calstand::config
