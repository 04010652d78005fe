#pragma once
// positions.csv (docs/formats.md): one row per plan step, a header row, columns in any order,
// unknown columns ignored. Pure: parses text already in memory, writes text.
//
// Columns read (all SI: m/s², rad/s, angles in degrees where the name says _deg):
//   index, kind (static|rate), t_start, t_end, samples          optional
//   cmd_<axis>_deg, enc_<axis>_deg                              optional, any axis names
//   qw,qx,qy,qz  or  alpha_deg,beta_deg,gamma_deg                one of the two required
//   qw_cmd,qx_cmd,qy_cmd,qz_cmd                                 optional
//   rate_x,rate_y,rate_z                                        where kind = rate (gyroscope)
//   acc_x,acc_y,acc_z  and/or  gyro_x,gyro_y,gyro_z             at least one triad
//   acc_std_x … acc_std_z, gyro_std_x … gyro_std_z              optional
// Decisions beyond the format's basics (docs/formats.md):
//   - blank lines and lines starting with '#' are skipped (a provenance header may lead);
//   - an empty cell in an optional column means "not given" for that row; in a required
//     column it is an error; a quadruple/triple must be complete or empty as a whole;
//   - a quaternion must have unit norm within 1e-3 and is normalised; the sign is free;
//   - without `kind` every row is static; without `index` rows are numbered 0, 1, …;
//   - Euler–Krylov angles are the paper's α, β, γ (docs/calibration.md), in degrees;
//   - `index` and `samples` may be written as whole floating-point numbers ("1000.0", "1e3");
//   - a UTF-8 byte-order mark before the header is skipped;
//   - a file may hold one triad's means only (Position::has_acc / has_gyro say which); a
//     column is missing only where it is needed: the rate of a rate step serves the
//     gyroscope, so an accelerometer-only file needs no rate_* columns.
// Every error is a calstand::LocatedError "FILE:LINE: column: what"; no partial result.

#include <string>
#include <string_view>
#include <vector>

#include "calibration/position.hpp"

namespace calstand::formats {

struct PositionsCsvOptions {
  // `standcal solve --attitude commanded`: the header must have qw_cmd…qz_cmd and every row
  // must fill them (else a LocatedError naming the line and the column).
  bool require_commanded_attitude = false;
};

calibration::Positions parse_positions_csv(std::string_view text, const std::string& filename,
                                           const PositionsCsvOptions& options = {});

// The lines of a positions.csv text, an upper bound of its data rows (for reserving memory).
std::size_t line_count(std::string_view text);

// Writes every column above (the quaternion form of the attitude), with cmd_/enc_ columns
// for axis_names in that order; values that a position lacks are left empty, and a triad's
// means only when some position has them. Doubles are written in the shortest form that
// reads back to the same value.
std::string write_positions_csv(const calibration::Positions& positions,
                                const std::vector<std::string>& axis_names);

}  // namespace calstand::formats
