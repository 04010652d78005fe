// positions.csv reader and writer; see positions_csv.hpp for the columns and the decisions.
//
// The header is resolved once into a table of field positions (Header), so a data row is
// read by index: no name lookup and no allocation per cell.
#include "formats/positions_csv.hpp"

#include <fast_float/fast_float.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstddef>
#include <map>
#include <optional>

#include "common/csv_split.hpp"
#include "common/located_error.hpp"

namespace calstand::formats {

namespace {

using calibration::Position;
using calibration::Positions;

constexpr std::size_t kAbsent = static_cast<std::size_t>(-1);

template <std::size_t N>
using Names = std::array<std::string_view, N>;  // lengths known at compile time (no strlen a cell)
template <std::size_t N>
using Fields = std::array<std::size_t, N>;  // field position of each column, kAbsent if none

constexpr Names<4> kQuat = {"qw", "qx", "qy", "qz"};
constexpr Names<4> kQuatCmd = {"qw_cmd", "qx_cmd", "qy_cmd", "qz_cmd"};
constexpr Names<3> kEuler = {"alpha_deg", "beta_deg", "gamma_deg"};
constexpr Names<3> kRate = {"rate_x", "rate_y", "rate_z"};
constexpr Names<3> kAcc = {"acc_x", "acc_y", "acc_z"};
constexpr Names<3> kGyro = {"gyro_x", "gyro_y", "gyro_z"};
constexpr Names<3> kAccStd = {"acc_std_x", "acc_std_y", "acc_std_z"};
constexpr Names<3> kGyroStd = {"gyro_std_x", "gyro_std_y", "gyro_std_z"};

// The header as field positions. A group's entries are all kAbsent or all present (checked).
struct Header {
  std::size_t fields = 0;
  std::size_t index = kAbsent, kind = kAbsent, t_start = kAbsent, t_end = kAbsent;
  std::size_t samples = kAbsent;
  Fields<4> quat{}, quat_cmd{};
  Fields<3> euler{}, rate{}, acc{}, gyro{}, acc_std{}, gyro_std{};
  struct StandColumn {
    std::size_t at;
    std::string name, axis;
    bool commanded;
  };
  std::vector<StandColumn> stand;  // cmd_<axis>_deg, enc_<axis>_deg
};

template <std::size_t N>
bool present(const Fields<N>& f) {
  return f[0] != kAbsent;
}

// No digit 1–9 before the exponent: a 0 read from it is a zero, not an underflow.
bool zero_mantissa(std::string_view number) {
  for (const char c : number) {
    if (c == 'e' || c == 'E') break;
    if (c >= '1' && c <= '9') return false;
  }
  return true;
}

// One data row: typed accessors by field position that throw LocatedError.
class Row {
 public:
  Row(const std::string& file, int line, const std::vector<std::string_view>& fields)
      : file_(file), line_(line), fields_(fields) {}

  // Empty optional when the column is absent or the cell is empty.
  std::optional<std::string_view> cell(std::size_t at) const {
    if (at == kAbsent || fields_[at].empty()) return std::nullopt;
    return fields_[at];
  }

  std::optional<double> number(std::size_t at, std::string_view name) const {
    const auto v = cell(at);
    if (!v) return std::nullopt;
    double x = 0.0;
    std::string_view s = *v;
    if (s.front() == '+') s.remove_prefix(1);
    // The common cell through fast_float (Debian's libfast-float-dev): the same correctly
    // rounded double as std::from_chars in fewer instructions (17 digits: 166 against 202;
    // 0.7 M of a 1,000-position standcal solve's 20 M). Anything else — ±∞, NaN, a 0 from
    // nonzero digits, not a number — goes to std::from_chars, whose verdicts the messages
    // follow: fast_float 3.9 reads an overflow as ±∞ and an underflow as 0 without a word.
    const char* end = s.data() + s.size();
    if (const auto fast = fast_float::from_chars(s.data(), end, x);
        fast.ec == std::errc() && fast.ptr == end && std::isfinite(x) &&
        (x != 0.0 || zero_mantissa(s)))
      return x;
    const auto [ptr, ec] = std::from_chars(s.data(), end, x);
    if (ec == std::errc::result_out_of_range) fail(name, quoted(*v) + " is out of range");
    if (ec != std::errc() || ptr != s.data() + s.size())
      fail(name, quoted(*v) + " is not a number");
    if (!std::isfinite(x)) fail(name, quoted(*v) + " is not a finite number");
    return x;
  }

  // An integer, also written as a whole floating-point number ("1000.0", "1e3").
  std::optional<int> integer(std::size_t at, std::string_view name) const {
    const auto v = cell(at);
    if (!v) return std::nullopt;
    int x = 0;
    const auto [ptr, ec] = std::from_chars(v->data(), v->data() + v->size(), x);
    if (ec == std::errc() && ptr == v->data() + v->size()) return x;
    double d = 0.0;
    std::string_view s = *v;
    if (s.front() == '+') s.remove_prefix(1);
    const auto [dptr, dec] = std::from_chars(s.data(), s.data() + s.size(), d);
    if (dec != std::errc() || dptr != s.data() + s.size() || !std::isfinite(d) ||
        d != std::floor(d) || std::abs(d) > 2147483647.0)
      fail(name, quoted(*v) + " is not an integer");
    return static_cast<int>(d);
  }

  // A group of columns (a quaternion, a vector) that must be complete or empty as a whole.
  template <std::size_t N>
  std::optional<std::array<double, N>> group(const Fields<N>& at, const Names<N>& names) const {
    if (!present(at)) return std::nullopt;
    std::array<double, N> out{};
    std::size_t given = 0;
    for (std::size_t i = 0; i < N; ++i) {
      if (const auto x = number(at[i], names[i])) {
        out[i] = *x;
        ++given;
      }
    }
    if (given == 0) return std::nullopt;
    if (given != N)
      for (std::size_t i = 0; i < N; ++i)
        if (!cell(at[i])) fail(names[i], "empty while the rest of its group is given");
    return out;
  }

  [[noreturn]] void fail(std::string_view column, const std::string& what) const {
    throw LocatedError(file_, line_, std::string(column), what);
  }

 private:
  static std::string quoted(std::string_view v) { return "'" + std::string(v) + "'"; }
  const std::string& file_;
  int line_;
  const std::vector<std::string_view>& fields_;
};

// Field positions of a group by name; a group half present names its first missing column.
template <std::size_t N>
Fields<N> find_group(const std::map<std::string_view, std::size_t>& columns, const Names<N>& names,
                     const std::string& file, int line) {
  Fields<N> f{};
  for (std::size_t i = 0; i < N; ++i) {
    const auto it = columns.find(names[i]);
    f[i] = it == columns.end() ? kAbsent : it->second;
  }
  for (std::size_t i = 0; i < N; ++i)
    if ((f[i] == kAbsent) != (f[0] == kAbsent))
      throw LocatedError(file, line, std::string(names[f[0] == kAbsent ? 0 : i]),
                         "missing (its group of columns is incomplete)");
  return f;
}

Header parse_header(const std::vector<std::string_view>& fields, const std::string& file, int line,
                    const PositionsCsvOptions& options) {
  std::map<std::string_view, std::size_t> columns;
  for (std::size_t i = 0; i < fields.size(); ++i) {
    if (fields[i].empty()) throw LocatedError(file, line, "", "empty column name in header");
    if (!columns.emplace(fields[i], i).second)
      throw LocatedError(file, line, std::string(fields[i]), "duplicate column");
  }
  const auto single = [&](const char* name) {
    const auto it = columns.find(name);
    return it == columns.end() ? kAbsent : it->second;
  };
  Header h;
  h.fields = fields.size();
  h.index = single("index"), h.kind = single("kind"), h.samples = single("samples");
  h.t_start = single("t_start"), h.t_end = single("t_end");
  h.quat = find_group(columns, kQuat, file, line);
  h.quat_cmd = find_group(columns, kQuatCmd, file, line);
  h.euler = find_group(columns, kEuler, file, line);
  h.rate = find_group(columns, kRate, file, line);
  h.acc = find_group(columns, kAcc, file, line);
  h.gyro = find_group(columns, kGyro, file, line);
  h.acc_std = find_group(columns, kAccStd, file, line);
  h.gyro_std = find_group(columns, kGyroStd, file, line);
  if (!present(h.quat) && !present(h.euler))
    throw LocatedError(file, line, "qw",
                       "missing: the attitude needs qw,qx,qy,qz or alpha_deg,beta_deg,gamma_deg");
  if (options.require_commanded_attitude && !present(h.quat_cmd))
    throw LocatedError(file, line, "qw_cmd",
                       "missing: the commanded attitude needs qw_cmd,qx_cmd,qy_cmd,qz_cmd");
  if (!present(h.acc) && !present(h.gyro))
    throw LocatedError(file, line, "acc_x",
                       "missing: the means of at least one triad are needed "
                       "(acc_x,acc_y,acc_z or gyro_x,gyro_y,gyro_z)");
  for (std::size_t i = 0; i < fields.size(); ++i) {
    const std::string name(fields[i]);
    const bool cmd = name.rfind("cmd_", 0) == 0, enc = name.rfind("enc_", 0) == 0;
    if ((cmd || enc) && name.size() > 8 && name.compare(name.size() - 4, 4, "_deg") == 0)
      h.stand.push_back({i, name, name.substr(4, name.size() - 8), cmd});
  }
  return h;
}

calibration::Quaternion unit_quaternion(const Row& row, const std::array<double, 4>& q,
                                        const char* column) {
  const double n = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  if (std::abs(n - 1.0) > 1e-3)
    row.fail(column, "quaternion norm " + std::to_string(n) + " is not 1 (within 1e-3)");
  return calibration::normalized({q[0], q[1], q[2], q[3]});
}

Eigen::Vector3d vec(const std::array<double, 3>& v) { return {v[0], v[1], v[2]}; }

// index, kind, times, samples and the stand angles of one row.
void read_step(const Row& row, const Header& h, Position& p) {
  if (const auto i = row.integer(h.index, "index")) p.index = *i;
  if (const auto kind = row.cell(h.kind)) {
    if (*kind == "static")
      p.kind = calibration::StepKind::static_step;
    else if (*kind == "rate")
      p.kind = calibration::StepKind::rate_step;
    else
      row.fail("kind", "'" + std::string(*kind) + "' is neither static nor rate");
  }
  p.t_start_s = row.number(h.t_start, "t_start").value_or(0.0);
  p.t_end_s = row.number(h.t_end, "t_end").value_or(0.0);
  p.samples = row.integer(h.samples, "samples").value_or(0);
  if (p.samples < 0) row.fail("samples", "negative");
  for (const auto& s : h.stand)
    if (const auto x = row.number(s.at, s.name)) (s.commanded ? p.cmd_deg : p.enc_deg)[s.axis] = *x;
}

void read_attitude(const Row& row, const Header& h, const PositionsCsvOptions& options,
                   Position& p) {
  if (const auto q = row.group(h.quat, kQuat)) {
    p.q_encoder = unit_quaternion(row, *q, "qw");
  } else if (const auto e = row.group(h.euler, kEuler)) {
    p.q_encoder = calibration::quaternion_from_euler_krylov((*e)[0] * calibration::kDegToRad,
                                                            (*e)[1] * calibration::kDegToRad,
                                                            (*e)[2] * calibration::kDegToRad);
  } else {
    row.fail(present(h.quat) ? "qw" : "alpha_deg", "empty cell: the row has no attitude");
  }
  if (const auto q = row.group(h.quat_cmd, kQuatCmd))
    p.q_commanded = unit_quaternion(row, *q, "qw_cmd");
  else if (options.require_commanded_attitude)
    row.fail("qw_cmd", "empty cell: the row has no commanded attitude");
}

// The table rate (where the gyroscope needs it) and the means and deviations of the triads
// the file holds.
void read_measurements(const Row& row, const Header& h, Position& p) {
  if (const auto r = row.group(h.rate, kRate)) p.rate_body_radps = vec(*r);
  // The rate serves only the gyroscope's reference: an accelerometer-only file does not use
  // its rate rows and needs no rate columns.
  if (p.kind == calibration::StepKind::rate_step && present(h.gyro)) {
    if (!present(h.rate)) row.fail("rate_x", "missing: a rate step needs rate_x,rate_y,rate_z");
    if (p.rate_body_radps.norm() == 0.0) row.fail("rate_x", "a rate step with zero table rate");
  }
  p.has_acc = present(h.acc);
  p.has_gyro = present(h.gyro);
  if (p.has_acc) {
    const auto acc = row.group(h.acc, kAcc);
    if (!acc) row.fail("acc_x", "empty cell in a required column");
    p.acc_mean_mps2 = vec(*acc);
  }
  if (p.has_gyro) {
    const auto gyro = row.group(h.gyro, kGyro);
    if (!gyro) row.fail("gyro_x", "empty cell in a required column");
    p.gyro_mean_radps = vec(*gyro);
  }
  if (const auto s = row.group(h.acc_std, kAccStd)) p.acc_std_mps2 = vec(*s);
  if (const auto s = row.group(h.gyro_std, kGyroStd)) p.gyro_std_radps = vec(*s);
  for (const auto& [sd, names] :
       {std::pair{p.acc_std_mps2, kAccStd}, std::pair{p.gyro_std_radps, kGyroStd}})
    if (sd)
      for (int i = 0; i < 3; ++i)
        if ((*sd)(i) < 0) row.fail(names[i], "negative standard deviation");
}

std::string number_text(double x) {
  char buf[64];
  const auto [ptr, ec] = std::to_chars(buf, buf + sizeof buf, x);
  (void)ec;
  return std::string(buf, ptr);
}

}  // namespace

// memchr's pace: this runs over the whole file (a byte-by-byte count was 2 M instructions for
// a 1,000-position file).
std::size_t line_count(std::string_view text) {
  std::size_t n = 1;
  for (std::size_t at = text.find('\n'); at != std::string_view::npos; at = text.find('\n', at + 1))
    ++n;
  return n;
}

Positions parse_positions_csv(std::string_view text, const std::string& filename,
                              const PositionsCsvOptions& options) {
  Positions out;
  out.reserve(line_count(text));
  std::optional<Header> header;
  std::vector<std::string_view> fields;
  int line_no = 0;
  std::size_t pos = text.substr(0, 3) == "\xEF\xBB\xBF" ? 3 : 0;  // UTF-8 byte-order mark
  while (pos < text.size()) {
    std::size_t eol = text.find('\n', pos);
    if (eol == std::string_view::npos) eol = text.size();
    const std::string_view line = trim_csv_blanks(text.substr(pos, eol - pos));
    pos = eol + 1;
    ++line_no;
    if (line.empty() || line.front() == '#') continue;
    split_csv_line(line, fields);
    if (!header) {
      header = parse_header(fields, filename, line_no, options);
      continue;
    }
    if (fields.size() != header->fields)
      throw LocatedError(filename, line_no, "",
                         "expected " + std::to_string(header->fields) +
                             " fields as in the header, found " + std::to_string(fields.size()));
    const Row row(filename, line_no, fields);
    Position& p = out.emplace_back();
    p.index = static_cast<int>(out.size() - 1);
    read_step(row, *header, p);
    read_attitude(row, *header, options, p);
    read_measurements(row, *header, p);
  }
  if (!header) throw LocatedError(filename, 0, "", "empty file: no header row");
  if (out.empty()) throw LocatedError(filename, line_no, "", "no data rows after the header");
  return out;
}

std::string write_positions_csv(const Positions& positions,
                                const std::vector<std::string>& axis_names) {
  bool any_acc = false, any_gyro = false;
  for (const auto& p : positions) any_acc |= p.has_acc, any_gyro |= p.has_gyro;
  std::string out = "index,kind,t_start,t_end,samples";
  for (const auto& a : axis_names) out += ",cmd_" + a + "_deg,enc_" + a + "_deg";
  out += ",qw,qx,qy,qz,qw_cmd,qx_cmd,qy_cmd,qz_cmd,rate_x,rate_y,rate_z";
  if (any_acc) out += ",acc_x,acc_y,acc_z";
  if (any_gyro) out += ",gyro_x,gyro_y,gyro_z";
  out += ",acc_std_x,acc_std_y,acc_std_z,gyro_std_x,gyro_std_y,gyro_std_z\n";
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
    if (any_acc) put_vec(p.has_acc ? std::optional(p.acc_mean_mps2) : std::nullopt);
    if (any_gyro) put_vec(p.has_gyro ? std::optional(p.gyro_mean_radps) : std::nullopt);
    put_vec(p.acc_std_mps2);
    put_vec(p.gyro_std_radps);
    out += "\n";
  }
  return out;
}

}  // namespace calstand::formats
