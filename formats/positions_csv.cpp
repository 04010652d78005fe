#include "formats/positions_csv.hpp"

#include <array>
#include <charconv>
#include <cmath>
#include <map>
#include <optional>

#include "common/located_error.hpp"

namespace calstand::formats {

namespace {

using calibration::Position;
using calibration::Positions;

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t' || s.front() == '\r')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

std::vector<std::string_view> split_fields(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    if (comma == std::string_view::npos) {
      out.push_back(trim(line.substr(start)));
      return out;
    }
    out.push_back(trim(line.substr(start, comma - start)));
    start = comma + 1;
  }
}

// One data row with the header's column map: typed accessors that throw LocatedError.
class Row {
 public:
  Row(const std::string& file, int line, const std::map<std::string, std::size_t>& columns,
      const std::vector<std::string_view>& fields)
      : file_(file), line_(line), columns_(columns), fields_(fields) {}

  bool has_column(const std::string& name) const { return columns_.count(name) != 0; }

  // Empty optional when the column is absent or the cell is empty.
  std::optional<std::string_view> cell(const std::string& name) const {
    const auto it = columns_.find(name);
    if (it == columns_.end()) return std::nullopt;
    const std::string_view v = fields_[it->second];
    if (v.empty()) return std::nullopt;
    return v;
  }

  std::optional<double> number(const std::string& name) const {
    const auto v = cell(name);
    if (!v) return std::nullopt;
    double x = 0.0;
    std::string_view s = *v;
    if (!s.empty() && s.front() == '+') s.remove_prefix(1);
    const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), x);
    if (ec == std::errc::result_out_of_range) fail(name, "'" + std::string(*v) + "' is out of range");
    if (ec != std::errc() || ptr != s.data() + s.size())
      fail(name, "'" + std::string(*v) + "' is not a number");
    if (!std::isfinite(x)) fail(name, "'" + std::string(*v) + "' is not a finite number");
    return x;
  }

  double required_number(const std::string& name) const {
    const auto x = number(name);
    if (!x) fail(name, "empty cell in a required column");
    return *x;
  }

  // An integer, also written as a whole floating-point number ("1000.0", "1e3").
  std::optional<int> integer(const std::string& name) const {
    const auto v = cell(name);
    if (!v) return std::nullopt;
    int x = 0;
    const auto [ptr, ec] = std::from_chars(v->data(), v->data() + v->size(), x);
    if (ec == std::errc() && ptr == v->data() + v->size()) return x;
    double d = 0.0;
    std::string_view s = *v;
    if (!s.empty() && s.front() == '+') s.remove_prefix(1);
    const auto [dptr, dec] = std::from_chars(s.data(), s.data() + s.size(), d);
    if (dec != std::errc() || dptr != s.data() + s.size() || !std::isfinite(d) || d != std::floor(d) ||
        std::abs(d) > 2147483647.0)
      fail(name, "'" + std::string(*v) + "' is not an integer");
    return static_cast<int>(d);
  }

  // A group of columns (a quaternion, a vector) that must be complete or empty as a whole.
  template <std::size_t N>
  std::optional<std::array<double, N>> group(const std::array<const char*, N>& names) const {
    std::array<double, N> out{};
    std::size_t given = 0;
    for (std::size_t i = 0; i < N; ++i) {
      if (const auto x = number(names[i])) {
        out[i] = *x;
        ++given;
      }
    }
    if (given == 0) return std::nullopt;
    if (given != N)
      for (std::size_t i = 0; i < N; ++i)
        if (!cell(names[i])) fail(names[i], "empty while the rest of its group is given");
    return out;
  }

  [[noreturn]] void fail(const std::string& column, const std::string& what) const {
    throw LocatedError(file_, line_, column, what);
  }

 private:
  const std::string& file_;
  int line_;
  const std::map<std::string, std::size_t>& columns_;
  const std::vector<std::string_view>& fields_;
};

constexpr std::array<const char*, 4> kQuat = {"qw", "qx", "qy", "qz"};
constexpr std::array<const char*, 4> kQuatCmd = {"qw_cmd", "qx_cmd", "qy_cmd", "qz_cmd"};
constexpr std::array<const char*, 3> kEuler = {"alpha_deg", "beta_deg", "gamma_deg"};
constexpr std::array<const char*, 3> kRate = {"rate_x", "rate_y", "rate_z"};
constexpr std::array<const char*, 3> kAcc = {"acc_x", "acc_y", "acc_z"};
constexpr std::array<const char*, 3> kGyro = {"gyro_x", "gyro_y", "gyro_z"};
constexpr std::array<const char*, 3> kAccStd = {"acc_std_x", "acc_std_y", "acc_std_z"};
constexpr std::array<const char*, 3> kGyroStd = {"gyro_std_x", "gyro_std_y", "gyro_std_z"};

calibration::Quaternion unit_quaternion(const Row& row, const std::array<double, 4>& q,
                                        const char* column) {
  const double n = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  if (std::abs(n - 1.0) > 1e-3)
    row.fail(column, "quaternion norm " + std::to_string(n) + " is not 1 (within 1e-3)");
  return calibration::normalized({q[0], q[1], q[2], q[3]});
}

Eigen::Vector3d vec(const std::array<double, 3>& v) { return {v[0], v[1], v[2]}; }

std::string number_text(double x) {
  char buf[64];
  const auto [ptr, ec] = std::to_chars(buf, buf + sizeof buf, x);
  (void)ec;
  return std::string(buf, ptr);
}

}  // namespace

Positions parse_positions_csv(std::string_view text, const std::string& filename,
                               const PositionsCsvOptions& options) {
  Positions out;
  std::map<std::string, std::size_t> columns;
  std::vector<std::string> header;
  std::vector<std::pair<std::string, std::string>> stand_columns;  // (column, axis) for cmd_/enc_
  bool have_header = false;
  int line_no = 0;
  std::size_t pos = 0;
  if (text.substr(0, 3) == "\xEF\xBB\xBF") pos = 3;  // UTF-8 byte-order mark
  while (pos < text.size()) {
    std::size_t eol = text.find('\n', pos);
    if (eol == std::string_view::npos) eol = text.size();
    const std::string_view line = trim(text.substr(pos, eol - pos));
    pos = eol + 1;
    ++line_no;
    if (line.empty() || line.front() == '#') continue;
    const std::vector<std::string_view> fields = split_fields(line);
    if (!have_header) {
      for (std::size_t i = 0; i < fields.size(); ++i) {
        const std::string name(fields[i]);
        if (name.empty()) throw LocatedError(filename, line_no, "", "empty column name in header");
        if (!columns.emplace(name, i).second)
          throw LocatedError(filename, line_no, name, "duplicate column");
        header.push_back(name);
      }
      const bool has_quat = columns.count("qw") || columns.count("qx");
      const bool has_euler = columns.count("alpha_deg");
      for (const auto& group : {kQuat, kQuatCmd})
        for (const char* c : group)
          if (columns.count(group[0]) != columns.count(c))
            throw LocatedError(filename, line_no, c, "missing (its group of columns is incomplete)");
      for (const auto& group : {kEuler, kRate, kAcc, kGyro, kAccStd, kGyroStd})
        for (const char* c : group)
          if (columns.count(group[0]) != columns.count(c))
            throw LocatedError(filename, line_no, c, "missing (its group of columns is incomplete)");
      if (!has_quat && !has_euler)
        throw LocatedError(filename, line_no, "qw",
                           "missing: the attitude needs qw,qx,qy,qz or alpha_deg,beta_deg,gamma_deg");
      if (options.require_commanded_attitude && !columns.count("qw_cmd"))
        throw LocatedError(filename, line_no, "qw_cmd",
                           "missing: the commanded attitude needs qw_cmd,qx_cmd,qy_cmd,qz_cmd");
      for (const char* c : kAcc)
        if (!columns.count(c)) throw LocatedError(filename, line_no, c, "missing required column");
      for (const char* c : kGyro)
        if (!columns.count(c)) throw LocatedError(filename, line_no, c, "missing required column");
      for (const auto& name : header) {
        const bool cmd = name.rfind("cmd_", 0) == 0, enc = name.rfind("enc_", 0) == 0;
        if ((cmd || enc) && name.size() > 8 && name.compare(name.size() - 4, 4, "_deg") == 0)
          stand_columns.emplace_back(name, name.substr(4, name.size() - 8));
      }
      have_header = true;
      continue;
    }
    if (fields.size() != header.size())
      throw LocatedError(filename, line_no, "",
                         "expected " + std::to_string(header.size()) + " fields as in the header, found " +
                             std::to_string(fields.size()));
    const Row row(filename, line_no, columns, fields);
    Position p;
    p.index = row.integer("index").value_or(static_cast<int>(out.size()));
    if (const auto kind = row.cell("kind")) {
      if (*kind == "static") p.kind = calibration::StepKind::static_step;
      else if (*kind == "rate") p.kind = calibration::StepKind::rate_step;
      else row.fail("kind", "'" + std::string(*kind) + "' is neither static nor rate");
    }
    p.t_start_s = row.number("t_start").value_or(0.0);
    p.t_end_s = row.number("t_end").value_or(0.0);
    p.samples = row.integer("samples").value_or(0);
    if (p.samples < 0) row.fail("samples", "negative");
    for (const auto& [column, axis] : stand_columns)
      if (const auto x = row.number(column)) (column[0] == 'c' ? p.cmd_deg : p.enc_deg)[axis] = *x;

    if (const auto q = row.group(kQuat)) {
      p.q_encoder = unit_quaternion(row, *q, "qw");
    } else if (const auto e = row.group(kEuler)) {
      p.q_encoder = calibration::quaternion_from_euler_krylov(
          (*e)[0] * calibration::kDegToRad, (*e)[1] * calibration::kDegToRad,
          (*e)[2] * calibration::kDegToRad);
    } else {
      row.fail(columns.count("qw") ? "qw" : "alpha_deg", "empty cell: the row has no attitude");
    }
    if (const auto q = row.group(kQuatCmd)) p.q_commanded = unit_quaternion(row, *q, "qw_cmd");
    else if (options.require_commanded_attitude) row.fail("qw_cmd", "empty cell: the row has no commanded attitude");

    if (const auto r = row.group(kRate)) p.rate_body_radps = vec(*r);
    if (p.kind == calibration::StepKind::rate_step) {
      if (!row.has_column("rate_x")) row.fail("rate_x", "missing: a rate step needs rate_x,rate_y,rate_z");
      if (p.rate_body_radps.norm() == 0.0) row.fail("rate_x", "a rate step with zero table rate");
    }
    const auto acc = row.group(kAcc), gyro = row.group(kGyro);
    if (!acc) row.fail("acc_x", "empty cell in a required column");
    if (!gyro) row.fail("gyro_x", "empty cell in a required column");
    p.acc_mean_mps2 = vec(*acc);
    p.gyro_mean_radps = vec(*gyro);
    if (const auto s = row.group(kAccStd)) p.acc_std_mps2 = vec(*s);
    if (const auto s = row.group(kGyroStd)) p.gyro_std_radps = vec(*s);
    for (const auto& [sd, names] : {std::pair{p.acc_std_mps2, kAccStd}, std::pair{p.gyro_std_radps, kGyroStd}})
      if (sd)
        for (int i = 0; i < 3; ++i)
          if ((*sd)(i) < 0) row.fail(names[i], "negative standard deviation");
    out.push_back(std::move(p));
  }
  if (!have_header) throw LocatedError(filename, 0, "", "empty file: no header row");
  if (out.empty()) throw LocatedError(filename, line_no, "", "no data rows after the header");
  return out;
}

std::string write_positions_csv(const Positions& positions, const std::vector<std::string>& axis_names) {
  std::string out = "index,kind,t_start,t_end,samples";
  for (const auto& a : axis_names) out += ",cmd_" + a + "_deg,enc_" + a + "_deg";
  out +=
      ",qw,qx,qy,qz,qw_cmd,qx_cmd,qy_cmd,qz_cmd,rate_x,rate_y,rate_z,acc_x,acc_y,acc_z,"
      "gyro_x,gyro_y,gyro_z,acc_std_x,acc_std_y,acc_std_z,gyro_std_x,gyro_std_y,gyro_std_z\n";
  const auto put = [&out](double x) { out += "," + number_text(x); };
  const auto put_vec = [&](const std::optional<Eigen::Vector3d>& v) {
    for (int i = 0; i < 3; ++i) v ? put((*v)(i)) : void(out += ",");
  };
  for (const auto& p : positions) {
    out += std::to_string(p.index);
    out += p.kind == calibration::StepKind::rate_step ? ",rate" : ",static";
    put(p.t_start_s);
    put(p.t_end_s);
    out += "," + std::to_string(p.samples);
    for (const auto& a : axis_names) {
      const auto c = p.cmd_deg.find(a), e = p.enc_deg.find(a);
      c != p.cmd_deg.end() ? put(c->second) : void(out += ",");
      e != p.enc_deg.end() ? put(e->second) : void(out += ",");
    }
    put(p.q_encoder.a), put(p.q_encoder.b), put(p.q_encoder.c), put(p.q_encoder.d);
    if (p.q_commanded) {
      put(p.q_commanded->a), put(p.q_commanded->b), put(p.q_commanded->c), put(p.q_commanded->d);
    } else {
      out += ",,,,";
    }
    put_vec(p.rate_body_radps);
    put_vec(p.acc_mean_mps2);
    put_vec(p.gyro_mean_radps);
    put_vec(p.acc_std_mps2);
    put_vec(p.gyro_std_radps);
    out += "\n";
  }
  return out;
}

}  // namespace calstand::formats
