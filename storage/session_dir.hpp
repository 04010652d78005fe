#pragma once
// SessionDir: state_dir/sessions/<id>/ (docs/api.md) — plan.toml, positions.csv,
// samples/NNN.npy, result.json, record.json. Every write is durable (durable_file.hpp); a
// step's samples are written before its positions.csv row, so positions.csv never names a
// step whose raw data is missing. positions.csv is rewritten whole (tmp + rename) at each
// step: it is small, and a reader never sees a half-appended row.

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "calibration/position.hpp"
#include "common/result.hpp"
#include "drivers/imu_source.hpp"

namespace calstand::daemon {

class SessionDir {
 public:
  explicit SessionDir(std::string path) : path_(std::move(path)) {}
  // Creates the directory with samples/ and writes plan.toml.
  static Result<SessionDir> create(const std::string& state_dir, const std::string& id,
                                   const std::string& plan_toml);
  static std::string path_for(const std::string& state_dir, const std::string& id);
  // "samples/NNN.npy" (at least three digits) of step `index` (0-based, the plan's order).
  static std::string samples_name(int index);

  // samples/NNN.npy ((N, 7): t s, acc m/s², gyro rad/s), then positions.csv with all rows.
  Result<void> write_step(int index, const std::vector<drivers::ImuSample>& samples,
                          const calibration::Positions& all_positions,
                          const std::vector<std::string>& axis_names) const;
  // The finished steps (empty when no step finished). Errors name the file and line.
  Result<calibration::Positions> read_positions() const;
  Result<void> write_json(const std::string& name, const nlohmann::json& doc) const;
  static std::string json_text(const nlohmann::json& doc);  // the bytes write_json writes
  Result<std::string> read(const std::string& name) const;
  bool exists(const std::string& name) const;
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

}  // namespace calstand::daemon
