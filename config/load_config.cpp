#include "config/load_config.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <set>

#include "config/axis_encoding.hpp"
#include "config/can_signal_map.hpp"
#include "config/read_text_file.hpp"
#include "config/toml_reader.hpp"
#include "protocol/dbc.hpp"
#include "protocol/register_codec.hpp"

namespace calstand::config {

namespace {

using protocol::RegisterKind;
using protocol::RegisterSpec;
using protocol::RegisterType;
using protocol::WordOrder;

template <typename E>
E pick(TomlTable& t, std::string_view key, const std::map<std::string, E>& choices,
       std::optional<E> fallback) {
  auto s = t.string(key);
  if (!s) {
    if (fallback) return *fallback;
    t.fail(key, "is required");
  }
  auto it = choices.find(*s);
  if (it == choices.end()) {
    std::string list;
    for (const auto& [name, v] : choices) list += (list.empty() ? "" : ", ") + ("\"" + name + "\"");
    t.fail(key, "\"" + *s + "\" is not one of " + list);
  }
  return it->second;
}

std::optional<protocol::Quantity> quantity_named(const std::string& s) {
  static const std::map<std::string, protocol::Quantity> names = {
      {"acc_x", protocol::Quantity::acc_x},
      {"acc_y", protocol::Quantity::acc_y},
      {"acc_z", protocol::Quantity::acc_z},
      {"gyro_x", protocol::Quantity::gyro_x},
      {"gyro_y", protocol::Quantity::gyro_y},
      {"gyro_z", protocol::Quantity::gyro_z},
      {"temperature", protocol::Quantity::temperature},
      {"counter", protocol::Quantity::counter}};
  auto it = names.find(s);
  if (it == names.end()) return std::nullopt;
  return it->second;
}

protocol::Quantity quantity(TomlTable& t) {
  const std::string s = t.required_string("quantity");
  auto q = quantity_named(s);
  if (!q)
    t.fail("quantity", "\"" + s +
                           "\" is not one of acc_x, acc_y, acc_z, gyro_x, gyro_y, gyro_z, "
                           "temperature, counter");
  return *q;
}

double positive(TomlTable& t, std::string_view key, double fallback) {
  auto v = t.number(key);
  if (v && !(*v > 0)) t.fail(key, "must be greater than 0");
  return v.value_or(fallback);
}

// How a register may be used: which kinds are allowed, whether the type is fixed.
struct RegisterRole {
  std::set<RegisterKind> kinds;
  RegisterKind default_kind;
  std::optional<RegisterType> fixed_type;  // command, status: uint16
};

RegisterSpec register_spec(TomlTable& t, const RegisterRole& role) {
  static const std::map<std::string, RegisterKind> kinds = {{"holding", RegisterKind::holding},
                                                            {"input", RegisterKind::input}};
  static const std::map<std::string, RegisterType> types = {{"int16", RegisterType::int16},
                                                            {"uint16", RegisterType::uint16},
                                                            {"int32", RegisterType::int32},
                                                            {"uint32", RegisterType::uint32},
                                                            {"float32", RegisterType::float32}};
  static const std::map<std::string, WordOrder> orders = {{"big", WordOrder::big},
                                                          {"little", WordOrder::little}};
  RegisterSpec r;
  auto address = t.integer_in("register", 0, 65535);
  if (!address) t.fail("register", "is required (the register address, 0..65535)");
  r.address = static_cast<uint16_t>(*address);
  r.kind = pick(t, "kind", kinds, std::optional(role.default_kind));
  if (!role.kinds.count(r.kind))
    t.fail("kind", role.kinds.size() == 1 ? "must be \"holding\" (it is written)"
                                          : "must be \"input\" or \"holding\"");
  if (role.fixed_type) {
    r.type = pick(t, "type", types, role.fixed_type);
    if (r.type != *role.fixed_type) t.fail("type", "must be \"uint16\"");
  } else {
    r.type = pick(t, "type", types, std::optional<RegisterType>());
  }
  r.word_order = pick(t, "word_order", orders, std::optional(WordOrder::big));
  if (auto s = t.number("scale")) {
    if (*s == 0.0) t.fail("scale", "must not be 0");
    r.scale = *s;
  }
  if (static_cast<int>(r.address) + protocol::register_count(r.type) > 65536)
    t.fail("register", "a 32-bit value needs two registers; the map ends at 65535");
  return r;
}

const RegisterRole kWritten{{RegisterKind::holding}, RegisterKind::holding, std::nullopt};
const RegisterRole kRead{
    {RegisterKind::holding, RegisterKind::input}, RegisterKind::input, std::nullopt};
const RegisterRole kCommand{{RegisterKind::holding}, RegisterKind::holding, RegisterType::uint16};
const RegisterRole kStatus{
    {RegisterKind::holding, RegisterKind::input}, RegisterKind::input, RegisterType::uint16};

// Every register standd writes or reads, with where the config names it: item 7 of the
// motion-envelope work, "nothing standd writes may land on another register".
struct RegisterUse {
  RegisterSpec spec;
  bool written = false;
  std::string key;  // "table.axis.command" (+ the axis name in `who`)
  std::string who;  // "axis \"outer\"" or "" for the heartbeat
  int line = 0;
};

void note_use(std::vector<RegisterUse>& uses, const TomlTable& t, const RegisterSpec& spec,
              bool written, const std::string& who) {
  uses.push_back({spec, written, t.path(), who, t.line_of("register")});
}

// The required sub-table `key` of `parent` ("is required (MEANING)" when absent), its register
// read into `spec` and noted in `uses`; the caller reads its other keys and finishes it.
TomlTable register_table(TomlTable& parent, std::string_view key, const RegisterRole& role,
                         const std::string& meaning, std::vector<RegisterUse>& uses,
                         const std::string& who, RegisterSpec& spec) {
  auto t = parent.table(key);
  if (!t) parent.fail(key, "is required (" + meaning + ")");
  spec = register_spec(*t, role);
  note_use(uses, *t, spec, role.kinds.size() == 1, who);
  return std::move(*t);
}

RegisterSpec required_register(TomlTable& parent, std::string_view key, const RegisterRole& role,
                               const std::string& meaning, std::vector<RegisterUse>& uses,
                               const std::string& who) {
  RegisterSpec r;
  register_table(parent, key, role, meaning, uses, who, r).finish();
  return r;
}

// A written register may share an address with nothing else of its kind: a heartbeat on a
// rate register would make the idle daemon spin the table.
void check_register_overlaps(const std::vector<RegisterUse>& uses, const std::string& source) {
  auto name = [](const RegisterUse& u) { return u.key + (u.who.empty() ? "" : " of " + u.who); };
  for (size_t j = 0; j < uses.size(); ++j) {
    for (size_t i = 0; i < j; ++i) {
      const RegisterUse& a = uses[i];
      const RegisterUse& b = uses[j];
      if (!a.written && !b.written) continue;
      if (a.spec.kind != b.spec.kind) continue;
      const int a0 = a.spec.address, a1 = a0 + protocol::register_count(a.spec.type);
      const int b0 = b.spec.address, b1 = b0 + protocol::register_count(b.spec.type);
      if (a0 >= b1 || b0 >= a1) continue;
      const int shared = std::max(a0, b0);
      throw LocatedError(source, b.line, b.key + ".register",
                         protocol::to_string(b.spec.kind) + " register " + std::to_string(shared) +
                             " of " + name(b) + " is also " + name(a) + " (line " +
                             std::to_string(a.line) + "): standd writes " +
                             (b.written ? name(b) : name(a)) +
                             ", the two must not share a register");
    }
  }
}

void read_daemon(TomlTable& root, DaemonConfig& d) {
  auto t = root.table("daemon");
  if (!t) return;
  if (auto api = t->string("api")) {
    const bool is_unix = api->rfind("unix:", 0) == 0 && api->size() > 5;
    const bool is_tcp = api->rfind("tcp:", 0) == 0;
    if (is_tcp) {
      const auto colon = api->rfind(':');
      const std::string port = api->substr(colon + 1);
      bool ok =
          colon > 4 && !port.empty() && port.find_first_not_of("0123456789") == std::string::npos;
      if (ok) {
        const long p = std::stol(port.substr(0, 6));
        ok = p >= 1 && p <= 65535;
      }
      if (!ok) t->fail("api", "\"" + *api + "\": expected \"tcp:HOST:PORT\" with a port 1..65535");
    } else if (!is_unix) {
      t->fail("api", "\"" + *api + "\": expected \"unix:PATH\" or \"tcp:HOST:PORT\"");
    }
    d.api = *api;
  }
  if (auto s = t->string("station")) {
    if (s->empty()) t->fail("station", "must not be empty");
    d.station = *s;
  }
  if (auto s = t->string("token_file")) d.token_file = *s;
  if (auto s = t->string("state_dir")) {
    if (s->empty()) t->fail("state_dir", "must not be empty");
    d.state_dir = *s;
  }
  if (auto v = t->strings("plans_dirs")) d.plans_dirs = *v;
  if (auto s = t->string("www_dir")) d.www_dir = *s;
  if (auto mb = t->integer_in("min_free_mb", 0, int64_t{1} << 30)) d.min_free_mb = *mb;
  d.log_format = pick(*t, "log_format", {{"text", LogFormat::text}, {"json", LogFormat::json}},
                      std::optional(LogFormat::text));
  if (d.api.rfind("tcp:", 0) == 0 && d.token_file.empty())
    t->fail("token_file", "is required when api is tcp (every route but /v1/health needs a token)");
  t->finish();
}

void read_site(TomlTable& root, calibration::Site& s) {
  auto t = root.table("site");
  if (!t) root.fail("site", "is required ([site] latitude_deg: gravity and Earth rate need it)");
  s.latitude_deg = t->required_number("latitude_deg");
  if (std::abs(s.latitude_deg) > 90.0) t->fail("latitude_deg", "must be within -90..90");
  s.height_m = t->number("height_m").value_or(0.0);
  if (s.height_m < -500.0 || s.height_m > 10000.0)
    t->fail("height_m", "must be within -500..10000 m");
  if (auto g = t->number("gravity_mps2")) {
    if (*g < 9.7 || *g > 9.9) t->fail("gravity_mps2", "must be a local g within 9.7..9.9 m/s²");
    s.gravity_mps2 = *g;
  }
  t->finish();
}

EulerKrylovDeg euler_krylov(TomlTable& parent, std::string_view key) {
  EulerKrylovDeg out;
  auto t = parent.table(key);
  if (!t) return out;
  out.alpha_deg = t->number("alpha_deg").value_or(0.0);
  out.beta_deg = t->number("beta_deg").value_or(0.0);
  out.gamma_deg = t->number("gamma_deg").value_or(0.0);
  t->finish();
  return out;
}

void read_stand(TomlTable& root, StandGeometry& g) {
  auto t = root.table("stand");
  if (!t) return;
  g.base = euler_krylov(*t, "base");
  g.mount = euler_krylov(*t, "mount");
  t->finish();
}

int bit(TomlTable& t, std::string_view key, std::optional<int> fallback) {
  auto v = t.integer_in(key, 0, 15);
  if (!v) {
    if (fallback) return *fallback;
    t.fail(key, "is required (a bit number 0..15)");
  }
  return static_cast<int>(*v);
}

// command = {register, …, move, rate, stop, reset}: the codes written to the command register.
AxisCommand read_command(TomlTable& t, std::vector<RegisterUse>& uses, const std::string& who) {
  AxisCommand cmd;
  auto c = register_table(t, "command", kCommand, "the register the move/rate/stop codes go to",
                          uses, who, cmd.reg);
  cmd.move = static_cast<uint16_t>(c.integer_in("move", 0, 65535).value_or(1));
  cmd.rate = static_cast<uint16_t>(c.integer_in("rate", 0, 65535).value_or(2));
  cmd.stop = static_cast<uint16_t>(c.integer_in("stop", 0, 65535).value_or(0));
  if (cmd.move == cmd.stop || cmd.rate == cmd.stop || cmd.move == cmd.rate)
    c.fail("move", "move, rate and stop must be three different values");
  if (auto r = c.integer_in("reset", 0, 65535)) {
    cmd.reset = static_cast<uint16_t>(*r);
    if (*cmd.reset == cmd.move || *cmd.reset == cmd.rate || *cmd.reset == cmd.stop)
      c.fail("reset", "must differ from move, rate and stop (it clears a latched fault)");
  }
  c.finish();
  return cmd;
}

AxisStatus read_status(TomlTable& t, std::vector<RegisterUse>& uses, const std::string& who) {
  AxisStatus st;
  auto s = register_table(t, "status", kStatus, "in_position and fault bits", uses, who, st.reg);
  st.in_position_bit = bit(s, "in_position_bit", std::nullopt);
  st.fault_bit = bit(s, "fault_bit", std::nullopt);
  if (s.has("interlock_ok_bit")) st.interlock_ok_bit = bit(s, "interlock_ok_bit", 0);
  if (s.has("watchdog_bit")) st.watchdog_bit = bit(s, "watchdog_bit", 0);
  std::set<int> bits{st.in_position_bit, st.fault_bit};
  const bool differ = bits.size() == 2 &&
                      (!st.interlock_ok_bit || bits.insert(*st.interlock_ok_bit).second) &&
                      (!st.watchdog_bit || bits.insert(*st.watchdog_bit).second);
  if (!differ)
    s.fail(st.watchdog_bit ? "watchdog_bit" : "fault_bit",
           "in_position_bit, fault_bit, interlock_ok_bit and watchdog_bit must differ");
  s.finish();
  return st;
}

// encoder = {register, kind, type, word_order, scale, modulo_deg}
void read_encoder(TomlTable& t, TableAxis& a, std::vector<RegisterUse>& uses,
                  const std::string& who) {
  auto e =
      register_table(t, "encoder", kRead, "where the measured angle is read", uses, who, a.encoder);
  if (auto m = e.number("modulo_deg")) {
    if (!(*m > 0 && *m <= 3600.0))
      e.fail("modulo_deg", "must be within 0..3600 (360 for one turn)");
    a.encoder_modulo_deg = *m;
  }
  e.finish();
}

// Travel: soft limits, or continuous = true (slip rings) and none; the drive's acceleration.
void read_travel(TomlTable& t, TableAxis& a) {
  a.continuous = t.boolean("continuous").value_or(false);
  if (a.continuous) {
    for (const char* k : {"min_deg", "max_deg"})
      if (t.has(k)) t.fail(k, "a continuous axis (continuous = true) has no travel limits");
    a.min_deg = -std::numeric_limits<double>::infinity();
    a.max_deg = std::numeric_limits<double>::infinity();
  } else {
    a.min_deg = t.number("min_deg").value_or(-180.0);
    a.max_deg = t.number("max_deg").value_or(180.0);
    if (!std::isfinite(a.min_deg) || !std::isfinite(a.max_deg))
      t.fail("max_deg", "limits must be finite (an axis without limits is continuous = true)");
    if (!(a.min_deg < a.max_deg)) t.fail("max_deg", "must be greater than min_deg");
  }
  if (auto r = t.number("max_rate_dps")) {
    if (*r < 0) t.fail("max_rate_dps", "must not be negative");
    a.max_rate_dps = *r;
  }
  if (auto acc = t.number("max_accel_dps2")) {
    if (!(*acc > 0 && std::isfinite(*acc))) t.fail("max_accel_dps2", "must be greater than 0");
    a.max_accel_dps2 = *acc;
  }
}

TableAxis read_axis(TomlTable& t, std::vector<RegisterUse>& uses) {
  TableAxis a;
  a.name = t.required_string("name");
  if (a.name.empty() ||
      a.name.find_first_not_of("abcdefghijklmnopqrstuvwxyz"
                               "ABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_") != std::string::npos)
    t.fail("name", "\"" + a.name + "\": use letters, digits and _ (it names CSV columns)");
  auto v = t.numbers("axis");
  if (!v) t.fail("axis", "is required (the axis unit vector in the parent's frame, [x, y, z])");
  if (v->size() != 3) t.fail("axis", "must have 3 components");
  Eigen::Vector3d axis((*v)[0], (*v)[1], (*v)[2]);
  if (!(axis.norm() > 1e-9)) t.fail("axis", "must not be the zero vector");
  a.axis = axis.normalized();
  read_travel(t, a);
  const std::string who = "axis \"" + a.name + "\"";
  a.target =
      required_register(t, "target", kWritten, "where the target angle is written", uses, who);
  read_encoder(t, a, uses, who);
  if (auto r = t.table("rate")) {
    a.rate = register_spec(*r, kWritten);
    note_use(uses, *r, *a.rate, true, who);
    r->finish();
    if (a.max_rate_dps <= 0)
      t.fail("max_rate_dps", "is required and > 0 on an axis with a rate register");
  }
  a.command = read_command(t, uses, who);
  a.status = read_status(t, uses, who);
  // A single-turn encoder cannot tell which turn of a longer travel the axis is on after
  // power-up (and so where the cable wrap stands): that needs a multi-turn encoder.
  if (a.encoder_modulo_deg && !a.continuous && a.max_deg - a.min_deg > *a.encoder_modulo_deg)
    t.fail("encoder", "modulo_deg " + std::to_string(*a.encoder_modulo_deg) +
                          " is less than the travel min_deg..max_deg: a single-turn encoder cannot "
                          "tell which turn a limited axis is on; use a multi-turn encoder or "
                          "continuous = true");
  check_axis_encoding(t, a);
  return a;
}

void read_table(TomlTable& root, TableConfig& tc) {
  auto t = root.table("table");
  if (!t) root.fail("table", "is required (the rotary table's transport and axes)");
  static const std::map<std::string, TableTransport> transports = {
      {"modbus-tcp", TableTransport::modbus_tcp}, {"modbus-rtu", TableTransport::modbus_rtu}};
  tc.transport = pick(*t, "transport", transports, std::optional<TableTransport>());
  if (tc.transport == TableTransport::modbus_tcp) {
    if (auto h = t->string("host")) {
      if (h->empty()) t->fail("host", "must not be empty");
      tc.host = *h;
    }
    tc.port = static_cast<int>(t->integer_in("port", 1, 65535).value_or(502));
    for (const char* k : {"device", "baud", "parity"})
      if (t->has(k)) t->fail(k, "belongs to transport \"modbus-rtu\", not \"modbus-tcp\"");
  } else {
    tc.device = t->required_string("device");
    if (tc.device.empty()) t->fail("device", "must not be empty");
    tc.baud = static_cast<int>(t->integer_in("baud", 300, 4000000).value_or(19200));
    static const std::map<std::string, char> parities = {
        {"N", 'N'}, {"E", 'E'}, {"O", 'O'}, {"none", 'N'}, {"even", 'E'}, {"odd", 'O'}};
    tc.parity = pick(*t, "parity", parities, std::optional<char>('E'));
    for (const char* k : {"host", "port"})
      if (t->has(k)) t->fail(k, "belongs to transport \"modbus-tcp\", not \"modbus-rtu\"");
  }
  tc.unit_id = static_cast<int>(t->integer_in("unit_id", 0, 247).value_or(1));
  tc.timeout_ms = static_cast<int>(t->integer_in("timeout_ms", 1, 60000).value_or(1000));
  tc.retries = static_cast<int>(t->integer_in("retries", 0, 100).value_or(3));
  tc.poll_interval_ms = static_cast<int>(t->integer_in("poll_interval_ms", 1, 10000).value_or(50));
  tc.move_timeout_s = positive(*t, "move_timeout_s", 120.0);

  auto axes = t->tables("axis");
  if (axes.empty()) t->fail("axis", "at least one [[table.axis]] is required");
  if (axes.size() > 3) axes[3].fail("name", "a stand has at most 3 axes");
  std::set<std::string> names;
  std::vector<RegisterUse> uses;
  for (auto& at : axes) {
    TableAxis a = read_axis(at, uses);
    at.finish();
    if (!names.insert(a.name).second) at.fail("name", "\"" + a.name + "\" is used twice");
    tc.axes.push_back(std::move(a));
  }
  if (auto h = t->table("heartbeat")) {
    Heartbeat hb;
    hb.reg = register_spec(*h, kCommand);  // a uint16 counter in a holding register
    note_use(uses, *h, hb.reg, true, "");
    hb.period_ms = static_cast<int>(h->integer_in("period_ms", 10, 60000).value_or(500));
    hb.watchdog_ms = static_cast<int>(
        h->integer_in("watchdog_ms", 20, 600000).value_or(5 * int64_t{hb.period_ms}));
    // The heartbeat waits behind at most one command attempt (timeout_ms): the two together
    // must fit in the drive's watchdog time, or a slow reply alone would trip it.
    if (tc.timeout_ms + hb.period_ms >= hb.watchdog_ms)
      h->fail(
          h->has("watchdog_ms") ? "watchdog_ms" : "period_ms",
          "table.timeout_ms (" + std::to_string(tc.timeout_ms) + ") + table.heartbeat.period_ms (" +
              std::to_string(hb.period_ms) + ") must be below table.heartbeat.watchdog_ms (" +
              std::to_string(hb.watchdog_ms) +
              "): a heartbeat that waits behind one slow command would trip the drive's watchdog");
    h->finish();
    tc.heartbeat = hb;
  }
  check_register_overlaps(uses, t->source_name());
  t->finish();
}

std::optional<uint32_t> can_id(TomlTable& t, std::string_view key, bool extended) {
  auto v = t.integer(key);
  if (!v) return std::nullopt;
  const int64_t max = extended ? 0x1FFFFFFF : 0x7FF;
  if (*v < 0 || *v > max)
    t.fail(key, std::to_string(*v) + " is not a " + (extended ? "29" : "11") + "-bit CAN id");
  return static_cast<uint32_t>(*v);
}

// Whether a DBC-style signal fits in 8 bytes: Intel counts up from the LSB, Motorola walks
// down from the MSB through the sawtooth numbering.
bool signal_fits(int start_bit, int length, protocol::ByteOrder order) {
  if (order == protocol::ByteOrder::little) return start_bit + length <= 64;
  int pos = start_bit;
  for (int i = 1; i < length; ++i) {
    pos = (pos % 8 == 0) ? pos + 15 : pos - 1;
    if (pos >= 64) return false;
  }
  return true;
}

protocol::CanSignalSpec read_signal(TomlTable& t) {
  static const std::map<std::string, protocol::ByteOrder> orders = {
      {"little", protocol::ByteOrder::little}, {"big", protocol::ByteOrder::big}};
  protocol::CanSignalSpec s;
  s.quantity = quantity(t);
  s.extended = t.boolean("extended").value_or(false);
  auto f = can_id(t, "frame", s.extended);
  if (!f) t.fail("frame", "is required (the CAN id carrying the signal)");
  s.frame_id = *f;
  s.start_bit = static_cast<int>(t.integer_in("start_bit", 0, 63).value_or(-1));
  if (s.start_bit < 0) t.fail("start_bit", "is required (0..63)");
  s.length = static_cast<int>(t.integer_in("length", 1, 64).value_or(-1));
  if (s.length < 0) t.fail("length", "is required (1..64 bits)");
  s.byte_order = pick(t, "byte_order", orders, std::optional(protocol::ByteOrder::little));
  if (!signal_fits(s.start_bit, s.length, s.byte_order))
    t.fail("length", "the signal runs past the 8 bytes of a classic CAN frame");
  s.is_signed = t.boolean("signed").value_or(true);
  if (auto v = t.number("scale")) {
    if (*v == 0.0) t.fail("scale", "must not be 0");
    s.scale = *v;
  }
  s.offset = t.number("offset").value_or(0.0);
  t.finish();
  return s;
}

protocol::SerialFrameSpec read_serial_frame(TomlTable& t) {
  using protocol::Checksum;
  using protocol::FieldType;
  static const std::map<std::string, Checksum> checksums = {
      {"none", Checksum::none},
      {"xor8", Checksum::xor8},
      {"sum8", Checksum::sum8},
      {"crc16-ccitt-false", Checksum::crc16_ccitt_false}};
  static const std::map<std::string, protocol::ByteOrder> orders = {
      {"little", protocol::ByteOrder::little}, {"big", protocol::ByteOrder::big}};
  static const std::map<std::string, std::pair<FieldType, int>> types = {
      {"int8", {FieldType::int8, 1}},      {"uint8", {FieldType::uint8, 1}},
      {"int16", {FieldType::int16, 2}},    {"uint16", {FieldType::uint16, 2}},
      {"int32", {FieldType::int32, 4}},    {"uint32", {FieldType::uint32, 4}},
      {"float32", {FieldType::float32, 4}}};
  protocol::SerialFrameSpec f;
  const std::string sync = t.string("sync").value_or("AA55");
  if (sync.empty() || sync.size() % 2 != 0 || sync.size() > 8 ||
      sync.find_first_not_of("0123456789abcdefABCDEF") != std::string::npos)
    t.fail("sync", "\"" + sync + "\": expected 1 to 4 bytes in hex, like \"AA55\"");
  f.sync.clear();
  for (size_t i = 0; i < sync.size(); i += 2)
    f.sync.push_back(static_cast<uint8_t>(std::stoul(sync.substr(i, 2), nullptr, 16)));
  f.checksum = pick(t, "checksum", checksums, std::optional(Checksum::none));
  f.byte_order = pick(t, "byte_order", orders, std::optional(protocol::ByteOrder::little));
  const int checksum_bytes = f.checksum == Checksum::none                ? 0
                             : f.checksum == Checksum::crc16_ccitt_false ? 2
                                                                         : 1;
  auto len = t.integer_in("length", 1, 1024);
  if (!len) t.fail("length", "is required (the whole frame in bytes, sync and checksum included)");
  f.length = static_cast<int>(*len);
  const int payload_end = f.length - checksum_bytes;
  if (payload_end <= static_cast<int>(f.sync.size()))
    t.fail("length", "leaves no room for fields after the sync word and before the checksum");
  auto fields = t.tables("field");
  if (fields.empty()) t.fail("field", "at least one field is required");
  for (auto& ft : fields) {
    protocol::SerialField sf;
    sf.quantity = quantity(ft);
    const std::string type = ft.required_string("type");
    auto it = types.find(type);
    if (it == types.end())
      ft.fail("type",
              "\"" + type + "\" is not one of int8, uint8, int16, uint16, int32, uint32, float32");
    sf.type = it->second.first;
    sf.offset = static_cast<int>(ft.integer_in("offset", 0, 1023).value_or(-1));
    if (sf.offset < 0) ft.fail("offset", "is required (bytes from the frame's first sync byte)");
    if (sf.offset < static_cast<int>(f.sync.size()) || sf.offset + it->second.second > payload_end)
      ft.fail("offset", "the field must lie between the sync word and the checksum");
    if (auto s = ft.number("scale")) {
      if (*s == 0.0) ft.fail("scale", "must not be 0");
      sf.scale = *s;
    }
    ft.finish();
    f.fields.push_back(sf);
  }
  t.finish();
  return f;
}

void require_six(TomlTable& t, std::string_view key, const std::vector<protocol::Quantity>& present,
                 const std::string& what) {
  static const char* kSix[] = {"acc_x", "acc_y", "acc_z", "gyro_x", "gyro_y", "gyro_z"};
  std::map<protocol::Quantity, int> count;
  for (auto q : present) ++count[q];
  for (const char* name : kSix) {
    auto q = *quantity_named(name);
    if (count[q] == 0) t.fail(key, std::string("no ") + what + " for " + name);
  }
  for (const auto& [q, n] : count)
    if (n > 1) t.fail(key, "two " + what + "s for the same quantity");
}

// transport, device or interface, and the line's speeds.
void read_imu_link(TomlTable& t, ImuConfig& imu) {
  static const std::map<std::string, ImuTransport> transports = {
      {"slcan", ImuTransport::slcan},
      {"socketcan", ImuTransport::socketcan},
      {"serial", ImuTransport::serial}};
  imu.transport = pick(t, "transport", transports, std::optional<ImuTransport>());
  if (imu.transport == ImuTransport::socketcan) {
    imu.interface = t.required_string("interface");
    if (imu.interface.empty()) t.fail("interface", "must not be empty (like \"can0\")");
    if (t.has("device")) t.fail("device", "socketcan uses interface, not device");
  } else {
    imu.device = t.required_string("device");
    if (imu.device.empty()) t.fail("device", "must not be empty");
    if (t.has("interface")) t.fail("interface", "only transport \"socketcan\" has an interface");
  }
  imu.baud = static_cast<int>(t.integer_in("baud", 300, 16000000).value_or(115200));
  imu.can_bitrate = static_cast<int>(t.integer_in("can_bitrate", 10000, 1000000).value_or(1000000));
  if (auto ms = t.number("read_interval_ms")) {
    if (!(*ms >= 0.0 && *ms <= 50.0)) t.fail("read_interval_ms", "must be within 0..50 ms");
    if (imu.transport == ImuTransport::socketcan)
      t.fail("read_interval_ms", "serial transports only");
    imu.read_interval_ms = *ms;
  }
}

// A CAN IMU's signals and sample_frame. With a DBC file the signals are its own, overridden
// per quantity by [[imu.signal]] (config/can_signal_map.hpp); load_stand_config checks the
// union once it has the file.
void check_can_signals(TomlTable& t, ImuConfig& imu,
                       const std::vector<protocol::Quantity>& quantities,
                       const std::set<std::pair<uint32_t, bool>>& frames) {
  const bool dbc = !imu.dbc.empty();
  if (!dbc) {
    if (imu.signals.empty())
      t.fail("signal", "a CAN IMU needs [[imu.signal]] entries or a dbc file");
    require_six(t, "signal", quantities, "[[imu.signal]]");
  }
  if (auto id = t.integer("sample_frame")) {
    if (*id < 0 || *id > 0x1FFFFFFF) t.fail("sample_frame", "is not a CAN id");
    imu.sample_frame = static_cast<uint32_t>(*id);
    if (!dbc) {
      bool found = false;
      for (const auto& f : frames) found = found || f.first == imu.sample_frame;
      if (!found) t.fail("sample_frame", "no [[imu.signal]] uses this frame");
    }
  } else if (dbc) {
    // decided by load_stand_config from the DBC's frames
  } else if (frames.size() == 1) {
    imu.sample_frame = frames.begin()->first;
  } else {
    t.fail("sample_frame",
           "is required when the signals span several frames (the frame that completes a "
           "sample)");
  }
}

// A serial IMU is described by its frame alone.
void check_serial_frame(TomlTable& t, const ImuConfig& imu) {
  if (!imu.signals.empty()) t.fail("signal", "a serial IMU is described by [imu.serial_frame]");
  if (!imu.serial_frame) t.fail("serial_frame", "is required for transport \"serial\"");
  std::vector<protocol::Quantity> q;
  for (const auto& f : imu.serial_frame->fields) q.push_back(f.quantity);
  require_six(t, "serial_frame", q, "field");
  if (t.has("sample_frame")) t.fail("sample_frame", "only CAN transports have frames");
}

std::optional<ImuNoise> read_imu_noise(TomlTable& t) {
  auto n = t.table("noise");
  if (!n) return std::nullopt;
  ImuNoise noise;
  noise.acc_density_mps2_per_rthz = n->required_number("acc_density");
  noise.gyro_density_radps_per_rthz = n->required_number("gyro_density");
  if (!(noise.acc_density_mps2_per_rthz > 0)) n->fail("acc_density", "must be greater than 0");
  if (!(noise.gyro_density_radps_per_rthz > 0)) n->fail("gyro_density", "must be greater than 0");
  n->finish();
  return noise;
}

void read_imu(TomlTable& root, ImuConfig& imu) {
  auto t = root.table("imu");
  if (!t) root.fail("imu", "is required (how the IMU stream arrives)");
  read_imu_link(*t, imu);
  if (auto d = t->string("dbc")) {
    if (d->empty()) t->fail("dbc", "must not be empty");
    if (imu.transport == ImuTransport::serial) t->fail("dbc", "only CAN transports use a DBC file");
    imu.dbc = *d;
    imu.dbc_line = t->line_of("dbc");
  }
  const bool is_can = imu.transport != ImuTransport::serial;
  std::vector<protocol::Quantity> quantities;
  std::set<std::pair<uint32_t, bool>> frames;
  for (auto& st : t->tables("signal")) {
    imu.signals.push_back(read_signal(st));
    quantities.push_back(imu.signals.back().quantity);
    frames.insert({imu.signals.back().frame_id, imu.signals.back().extended});
  }
  if (auto sf = t->table("serial_frame")) {
    if (is_can) sf->fail("", "belongs to transport \"serial\"");
    imu.serial_frame = read_serial_frame(*sf);
  }
  if (is_can)
    check_can_signals(*t, imu, quantities, frames);
  else
    check_serial_frame(*t, imu);
  imu.noise = read_imu_noise(*t);
  t->finish();
}

}  // namespace

StandConfig parse_stand_config(std::string_view toml_text, const std::string& source_name) {
  const toml::table doc = parse_toml(toml_text, source_name);
  TomlTable root(doc, "", source_name);
  StandConfig c;
  c.source_path = source_name;
  root.ignore("sim");  // sim_stand's truth model, parsed by sim_stand
  read_daemon(root, c.daemon);
  read_site(root, c.site);
  read_stand(root, c.stand);
  read_table(root, c.table);
  read_imu(root, c.imu);
  read_lab(root, c.lab);
  root.finish();
  return c;
}

namespace {

// The union of the DBC's signals and [[imu.signal]] (the latter win per quantity) must carry
// the six quantities, and sample_frame must be one of its frames.
void check_dbc(StandConfig& c) {
  ImuConfig& imu = c.imu;
  const int line = imu.dbc_line;
  const std::filesystem::path config_dir = std::filesystem::path(c.source_path).parent_path();
  if (std::filesystem::path(imu.dbc).is_relative() && !config_dir.empty())
    imu.dbc = (config_dir / imu.dbc).lexically_normal().string();
  const std::vector<protocol::CanSignalSpec> merged = merge_can_signals(
      protocol::dbc_signals(protocol::parse_dbc(read_text_file(imu.dbc), imu.dbc), imu.dbc),
      imu.signals);
  static const protocol::Quantity kSix[] = {protocol::Quantity::acc_x,  protocol::Quantity::acc_y,
                                            protocol::Quantity::acc_z,  protocol::Quantity::gyro_x,
                                            protocol::Quantity::gyro_y, protocol::Quantity::gyro_z};
  static const char* kNames[] = {"acc_x", "acc_y", "acc_z", "gyro_x", "gyro_y", "gyro_z"};
  for (int i = 0; i < 6; ++i) {
    const bool found =
        std::any_of(merged.begin(), merged.end(),
                    [&](const protocol::CanSignalSpec& s) { return s.quantity == kSix[i]; });
    if (!found)
      throw LocatedError(c.source_path, line, "imu.dbc",
                         std::string("neither ") + imu.dbc + " nor [[imu.signal]] gives " +
                             kNames[i] +
                             " (name the DBC signal after the quantity, or add an [[imu.signal]])");
  }
  std::set<uint32_t> frames;
  for (const auto& s : merged) frames.insert(s.frame_id);
  if (imu.sample_frame == 0 && frames.size() == 1) imu.sample_frame = *frames.begin();
  if (!frames.count(imu.sample_frame))
    throw LocatedError(c.source_path, line, "imu.sample_frame",
                       "is required and must be one of the signals' frames (the frame that "
                       "completes a sample)");
  imu.resolved_signals = merged;
}

}  // namespace

StandConfig load_stand_config(const std::string& path) {
  return load_stand_config_text(read_text_file(path), path);
}

StandConfig load_stand_config_text(std::string_view text, const std::string& path) {
  StandConfig c = parse_stand_config(text, path);
  if (!c.imu.dbc.empty() && c.imu.transport != ImuTransport::serial) check_dbc(c);
  return c;
}

}  // namespace calstand::config
