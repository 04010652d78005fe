#pragma once
// Raw samples as CSV (docs/formats.md): the same table as the NPY file, columns
// t (s, monotonic), acc_x, acc_y, acc_z (m/s²), gyro_x, gyro_y, gyro_z (rad/s), by name.
// Pure: parses text already in memory, writes text.
//
// Conventions (as positions.csv, docs/noise-and-ekf.md): a header row naming the columns, in
// any order, unknown columns ignored; blank lines and lines starting with '#' skipped; every
// cell of the seven columns must be a finite number; t must be non-decreasing. Errors are
// calstand::LocatedError "FILE:LINE: column: what"; no partial result.

#include <array>
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace calstand::formats {

inline constexpr std::array<const char*, 7> kSampleColumns = {"t",      "acc_x",  "acc_y", "acc_z",
                                                              "gyro_x", "gyro_y", "gyro_z"};

// An (N, 7) table in the column order of kSampleColumns, row-major (as the NPY file).
struct SampleTable {
  std::size_t rows = 0;
  std::vector<double> data;  // rows × 7
  double at(std::size_t row, std::size_t col) const { return data[row * 7 + col]; }
};

SampleTable parse_samples_csv(std::string_view text, const std::string& filename);

// Header row plus one row per sample, shortest round-trip formatting of each double.
std::string write_samples_csv(const double* data, std::size_t rows);

}  // namespace calstand::formats
