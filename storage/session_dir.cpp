#include "storage/session_dir.hpp"

#include <cstdio>
#include <filesystem>

#include "common/durable_file.hpp"
#include "common/located_error.hpp"
#include "common/read_file.hpp"
#include "formats/npy.hpp"
#include "formats/positions_csv.hpp"

namespace calstand::daemon {

std::string SessionDir::path_for(const std::string& state_dir, const std::string& id) {
  return (std::filesystem::path(state_dir) / "sessions" / id).string();
}

std::string SessionDir::samples_name(int index) {
  char name[32];
  std::snprintf(name, sizeof name, "samples/%03d.npy", index);
  return name;
}

Result<SessionDir> SessionDir::create(const std::string& state_dir, const std::string& id,
                                      const std::string& plan_toml) {
  SessionDir dir(path_for(state_dir, id));
  if (auto ok = make_directory_durably(dir.path_ + "/samples"); !ok) return ok.error();
  if (auto ok = write_file_durably(dir.path_ + "/plan.toml", plan_toml); !ok) return ok.error();
  return dir;
}

Result<void> SessionDir::write_step(int index, const std::vector<drivers::ImuSample>& samples,
                                    const calibration::Positions& all_positions,
                                    const std::vector<std::string>& axis_names) const {
  std::vector<double> rows;
  rows.reserve(samples.size() * 7);
  for (const auto& s : samples) {
    rows.push_back(static_cast<double>(s.t_ns) * 1e-9);
    for (int k = 0; k < 3; ++k) rows.push_back(s.acc_mps2[k]);
    for (int k = 0; k < 3; ++k) rows.push_back(s.gyro_radps[k]);
  }
  if (auto ok = write_file_durably(path_ + "/" + samples_name(index),
                                   formats::encode_npy_f64(rows.data(), samples.size(), 7));
      !ok)
    return ok;
  return write_file_durably(path_ + "/positions.csv",
                            formats::write_positions_csv(all_positions, axis_names));
}

Result<calibration::Positions> SessionDir::read_positions() const {
  const std::string file = path_ + "/positions.csv";
  if (!std::filesystem::exists(file)) return calibration::Positions{};
  auto text = read_file(file);
  if (!text) return text.error();
  try {
    return formats::parse_positions_csv(*text, file);
  } catch (const LocatedError& e) {
    return Error{e.what()};
  }
}

Result<void> SessionDir::write_json(const std::string& name, const nlohmann::json& doc) const {
  return write_file_durably(path_ + "/" + name, json_text(doc));
}

std::string SessionDir::json_text(const nlohmann::json& doc) { return doc.dump(2) + "\n"; }

Result<std::string> SessionDir::read(const std::string& name) const {
  return read_file(path_ + "/" + name);
}

bool SessionDir::exists(const std::string& name) const {
  return std::filesystem::exists(path_ + "/" + name);
}

}  // namespace calstand::daemon
