#include "sim_stand/sim_config.hpp"

#include <toml++/toml.h>

#include <Eigen/LU>
#include <cmath>
#include <set>
#include <sstream>

#include "common/located_error.hpp"
#include "common/read_file.hpp"

namespace calstand::sim {
namespace {

// Reads one table of [sim] with located errors: every key read is remembered so that an
// unknown (misspelt) key is reported instead of silently ignored.
class TableReader {
 public:
  TableReader(const toml::table& t, std::string prefix, const std::string& file)
      : t_(t), prefix_(std::move(prefix)), file_(file) {}

  ~TableReader() = default;

  [[noreturn]] void fail(const toml::node* node, const std::string& key,
                         const std::string& what) const {
    const int line = node ? static_cast<int>(node->source().begin.line)
                          : static_cast<int>(t_.source().begin.line);
    throw LocatedError(file_, line, prefix_ + key, what);
  }

  const toml::node* get(const std::string& key) {
    seen_.insert(key);
    return t_.get(key);
  }

  void number(const std::string& key, double& out, double min = -INFINITY, double max = INFINITY) {
    const toml::node* n = get(key);
    if (!n) return;
    double v;
    if (auto i = n->value_exact<int64_t>()) {
      v = static_cast<double>(*i);
    } else if (auto d = n->value_exact<double>()) {
      v = *d;
    } else {
      fail(n, key, "expected a number");
    }
    if (!std::isfinite(v)) fail(n, key, "must be finite");
    if (v < min || v > max) {
      std::ostringstream s;
      s << "must be in [" << min << ", " << max << "], got " << v;
      fail(n, key, s.str());
    }
    out = v;
  }

  void integer(const std::string& key, int& out, int64_t min, int64_t max) {
    const toml::node* n = get(key);
    if (!n) return;
    auto i = n->value_exact<int64_t>();
    if (!i) fail(n, key, "expected an integer");
    if (*i < min || *i > max) {
      fail(n, key, "must be in [" + std::to_string(min) + ", " + std::to_string(max) + "]");
    }
    out = static_cast<int>(*i);
  }

  void boolean(const std::string& key, bool& out) {
    const toml::node* n = get(key);
    if (!n) return;
    auto b = n->value_exact<bool>();
    if (!b) fail(n, key, "expected true or false");
    out = *b;
  }

  void string(const std::string& key, std::string& out) {
    const toml::node* n = get(key);
    if (!n) return;
    auto s = n->value_exact<std::string>();
    if (!s) fail(n, key, "expected a string");
    out = *s;
  }

  static double element(const TableReader& r, const toml::node& n, const std::string& key) {
    if (auto i = n.value_exact<int64_t>()) return static_cast<double>(*i);
    if (auto d = n.value_exact<double>()) {
      if (std::isfinite(*d)) return *d;
    }
    r.fail(&n, key, "expected finite numbers");
  }

  void vector3(const std::string& key, Eigen::Vector3d& out) {
    const toml::node* n = get(key);
    if (!n) return;
    const toml::array* a = n->as_array();
    if (!a || a->size() != 3) fail(n, key, "expected an array of 3 numbers");
    for (int i = 0; i < 3; ++i) out[i] = element(*this, *a->get(i), key);
  }

  void matrix3(const std::string& key, Eigen::Matrix3d& out) {
    const toml::node* n = get(key);
    if (!n) return;
    const toml::array* a = n->as_array();
    if (!a || a->size() != 3) fail(n, key, "expected 3 rows of 3 numbers");
    for (int r = 0; r < 3; ++r) {
      const toml::array* row = a->get(r)->as_array();
      if (!row || row->size() != 3) fail(a->get(r), key, "expected 3 rows of 3 numbers");
      for (int c = 0; c < 3; ++c) out(r, c) = element(*this, *row->get(c), key);
    }
  }

  // Call after reading every key: names the first key nobody asked for.
  void reject_unknown() const {
    for (const auto& [k, v] : t_) {
      if (!seen_.count(std::string(k.str()))) fail(&v, std::string(k.str()), "unknown key");
    }
  }

  const toml::table& table() const { return t_; }
  const std::string& prefix() const { return prefix_; }

 private:
  const toml::table& t_;
  std::string prefix_;
  const std::string& file_;
  std::set<std::string> seen_;
};

const toml::table* subtable(TableReader& r, const std::string& key) {
  const toml::node* n = r.get(key);
  if (!n) return nullptr;
  const toml::table* t = n->as_table();
  if (!t) r.fail(n, key, "expected a table");
  return t;
}

void read_triad(const toml::table& t, const std::string& prefix, const std::string& file,
                TriadTruth& out) {
  TableReader r(t, prefix, file);
  r.vector3("bias", out.B);
  r.matrix3("misalignment", out.M);
  // scale_error and nonorthogonality are the short form: diagonal, and symmetric pairs split
  // evenly (δ_jk = δ_kj = p_jk / 2). misalignment, when also given, wins.
  Eigen::Vector3d scale = out.M.diagonal();
  const bool has_scale = t.contains("scale_error");
  r.vector3("scale_error", scale);
  const bool has_pairs = t.contains("nonorthogonality");
  Eigen::Vector3d pairs(0, 0, 0);  // xy, xz, yz
  if (const toml::table* p = subtable(r, "nonorthogonality")) {
    TableReader pr(*p, prefix + "nonorthogonality.", file);
    pr.number("xy", pairs[0]);
    pr.number("xz", pairs[1]);
    pr.number("yz", pairs[2]);
    pr.reject_unknown();
  }
  if (t.contains("misalignment") && (has_scale || has_pairs)) {
    r.fail(t.get("misalignment"), "misalignment",
           "give either misalignment or scale_error/nonorthogonality, not both");
  }
  if (has_scale) out.M.diagonal() = scale;
  if (has_pairs) out.set_nonorthogonality(pairs);
  r.number("white", out.white, 0.0);
  r.number("bias_instability", out.bias_instability, 0.0);
  r.number("bias_instability_tau_s", out.bias_instability_tau_s, 1e-3);
  r.number("random_walk", out.random_walk, 0.0);
  r.number("quantization", out.quantization, 0.0);
  r.reject_unknown();
  if ((Eigen::Matrix3d::Identity() + out.M).determinant() <= 0.1) {
    throw LocatedError(file, static_cast<int>(t.source().begin.line), prefix + "misalignment",
                       "I + M is singular or far from identity");
  }
}

void read_table(const toml::table& t, const std::string& file, TableTruth& out) {
  TableReader r(t, "sim.table.", file);
  r.number("max_accel_dps2", out.max_accel_dps2, 1e-3);
  r.number("position_tolerance_deg", out.position_tolerance_deg, 1e-9);
  r.number("rate_tolerance_dps", out.rate_tolerance_dps, 1e-9);
  r.number("settle_overshoot_deg", out.settle_overshoot_deg, 0.0, 10.0);
  r.number("settle_tau_s", out.settle_tau_s, 1e-3, 60.0);
  r.number("settle_freq_hz", out.settle_freq_hz, 0.0, 1000.0);
  r.integer("heartbeat_missed_periods", out.heartbeat_missed_periods, 1, 1000);
  if (const toml::node* n = r.get("axis")) {
    const toml::array* a = n->as_array();
    if (!a) r.fail(n, "axis", "expected [[sim.table.axis]] tables");
    for (size_t i = 0; i < a->size(); ++i) {
      const toml::table* at = a->get(i)->as_table();
      if (!at) r.fail(a->get(i), "axis", "expected a table");
      AxisTruth axis;
      TableReader ar(*at, "sim.table.axis[" + std::to_string(i) + "].", file);
      ar.string("name", axis.name);
      if (axis.name.empty()) ar.fail(nullptr, "name", "required");
      ar.number("bias_arcsec", axis.bias_arcsec, -36000.0, 36000.0);
      ar.number("random_arcsec", axis.random_arcsec, 0.0, 36000.0);
      ar.number("encoder_noise_arcsec", axis.encoder_noise_arcsec, 0.0, 36000.0);
      ar.reject_unknown();
      for (const AxisTruth& other : out.axes) {
        if (other.name == axis.name) ar.fail(at->get("name"), "name", "duplicate axis");
      }
      out.axes.push_back(axis);
    }
  }
  r.reject_unknown();
}

void read_faults(const toml::table& t, const std::string& file, Faults& out) {
  TableReader r(t, "sim.faults.", file);
  r.number("modbus_timeout_percent", out.modbus_timeout_percent, 0.0, 100.0);
  r.number("modbus_exception_percent", out.modbus_exception_percent, 0.0, 100.0);
  r.integer("drop_connection_after_requests", out.drop_connection_after_requests, 0, 1 << 30);
  r.number("drop_connection_every_s", out.drop_connection_every_s, 0.0);
  r.string("fault_axis", out.fault_axis);
  r.integer("fault_on_move", out.fault_on_move, 1, 1 << 30);
  r.string("never_in_position_axis", out.never_in_position_axis);
  r.number("can_loss_percent", out.can_loss_percent, 0.0, 100.0);
  r.number("can_corrupt_percent", out.can_corrupt_percent, 0.0, 100.0);
  r.number("imu_stall_after_s", out.imu_stall_after_s, 0.0);
  r.number("imu_stall_for_s", out.imu_stall_for_s, 0.0);
  r.number("power_off_s", out.power_off_s, 0.0, 600.0);
  r.number("backlog_s", out.backlog_s, 0.0, 60.0);
  r.reject_unknown();
  if (out.modbus_timeout_percent + out.modbus_exception_percent > 100.0) {
    r.fail(t.get("modbus_exception_percent"), "modbus_exception_percent",
           "timeouts and exceptions together exceed 100 %");
  }
  if (out.can_loss_percent + out.can_corrupt_percent > 100.0) {
    r.fail(t.get("can_corrupt_percent"), "can_corrupt_percent",
           "loss and corruption together exceed 100 %");
  }
}

}  // namespace

SimConfig parse_sim_config(std::string_view toml_text, const std::string& name) {
  toml::table doc;
  try {
    doc = toml::parse(toml_text, name);
  } catch (const toml::parse_error& e) {
    throw LocatedError(name, static_cast<int>(e.source().begin.line), "",
                       std::string(e.description()));
  }
  SimConfig cfg;
  const toml::node* simnode = doc.get("sim");
  if (!simnode) return cfg;
  const toml::table* sim = simnode->as_table();
  if (!sim)
    throw LocatedError(name, static_cast<int>(simnode->source().begin.line), "sim",
                       "expected a table");
  TableReader r(*sim, "sim.", name);
  if (const toml::node* n = r.get("seed")) {
    auto v = n->value_exact<int64_t>();
    if (!v || *v < 0) r.fail(n, "seed", "expected a non-negative integer");
    cfg.seed = static_cast<uint64_t>(*v);
  }
  r.number("imu_rate_hz", cfg.imu_rate_hz, 100.0, 2000.0);
  r.number("delivery_ms", cfg.delivery_ms, 1.0, 20.0);
  r.number("temperature_c", cfg.temperature_c, -100.0, 200.0);
  r.boolean("slcan_timestamps", cfg.slcan_timestamps);
  r.boolean("slcan_wait_open", cfg.slcan_wait_open);
  if (const toml::table* t = subtable(r, "accelerometer"))
    read_triad(*t, "sim.accelerometer.", name, cfg.accelerometer);
  if (const toml::table* t = subtable(r, "gyroscope"))
    read_triad(*t, "sim.gyroscope.", name, cfg.gyroscope);
  if (const toml::table* t = subtable(r, "table")) read_table(*t, name, cfg.table);
  if (const toml::table* t = subtable(r, "faults")) read_faults(*t, name, cfg.faults);
  r.reject_unknown();
  return cfg;
}

SimConfig load_sim_config(const std::string& path) {
  return parse_sim_config(read_file_or_throw(path), path);
}

const AxisTruth* find_axis_truth(const TableTruth& table, std::string_view name) {
  for (const AxisTruth& a : table.axes) {
    if (a.name == name) return &a;
  }
  return nullptr;
}

}  // namespace calstand::sim
