#include "protocol/dbc.hpp"

#include <bitset>
#include <cctype>
#include <charconv>
#include <cmath>

#include "common/located_error.hpp"
#include "protocol/can_frame.hpp"
#include "protocol/can_signal.hpp"

namespace calstand::protocol {

namespace {

// A cursor over one line with the few token rules DBC needs.
class Cursor {
 public:
  Cursor(std::string_view s, const std::string& file, int line) : s_(s), file_(file), line_(line) {}

  void skip_ws() {
    while (i_ < s_.size() && (s_[i_] == ' ' || s_[i_] == '\t')) ++i_;
  }
  bool at_end() {
    skip_ws();
    return i_ >= s_.size();
  }
  bool try_char(char c) {
    skip_ws();
    if (i_ < s_.size() && s_[i_] == c) {
      ++i_;
      return true;
    }
    return false;
  }
  void expect(char c, const std::string& key) {
    if (!try_char(c)) fail(key, std::string("expected '") + c + "'" + here());
  }
  std::string_view identifier(const std::string& key) {
    skip_ws();
    const size_t b = i_;
    while (i_ < s_.size() && (std::isalnum(static_cast<unsigned char>(s_[i_])) || s_[i_] == '_'))
      ++i_;
    if (i_ == b) fail(key, "expected a name" + here());
    return s_.substr(b, i_ - b);
  }
  template <typename T>
  T integer(const std::string& key) {
    skip_ws();
    T v{};
    auto [p, ec] = std::from_chars(s_.data() + i_, s_.data() + s_.size(), v);
    if (ec != std::errc()) fail(key, "expected an integer" + here());
    i_ = static_cast<size_t>(p - s_.data());
    return v;
  }
  double number(const std::string& key) {
    skip_ws();
    // from_chars for double rejects a leading '+', which DBC writers emit.
    if (i_ < s_.size() && s_[i_] == '+') ++i_;
    double v = 0;
    auto [p, ec] = std::from_chars(s_.data() + i_, s_.data() + s_.size(), v);
    if (ec != std::errc() || !std::isfinite(v)) fail(key, "expected a number" + here());
    i_ = static_cast<size_t>(p - s_.data());
    return v;
  }
  std::string quoted(const std::string& key) {
    expect('"', key);
    const size_t b = i_;
    while (i_ < s_.size() && s_[i_] != '"') ++i_;
    if (i_ >= s_.size()) fail(key, "unterminated string");
    return std::string(s_.substr(b, i_++ - b));
  }
  char peek() {
    skip_ws();
    return i_ < s_.size() ? s_[i_] : '\0';
  }
  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    throw LocatedError(file_, line_, key, what);
  }

 private:
  std::string here() const {
    if (i_ >= s_.size()) return " at the end of the line";
    return " at column " + std::to_string(i_ + 1);
  }
  std::string_view s_;
  const std::string& file_;
  int line_;
  size_t i_ = 0;
};

DbcMessage parse_message(Cursor& c, int line) {
  DbcMessage m;
  m.line = line;
  const auto raw_id = c.integer<uint64_t>("BO_");
  if (raw_id & 0x80000000u) {
    m.extended = true;
    m.id = static_cast<uint32_t>(raw_id & 0x7FFFFFFFu);
    if (m.id > kCanExtendedIdMax || raw_id > 0xFFFFFFFFu) c.fail("BO_", "extended id out of range");
  } else {
    m.id = static_cast<uint32_t>(raw_id);
    if (m.id > kCanStandardIdMax) {
      c.fail("BO_", "standard id " + std::to_string(raw_id) +
                        " exceeds 0x7FF (extended ids have bit 31 set in DBC)");
    }
  }
  m.name = std::string(c.identifier("BO_"));
  c.expect(':', "BO_ " + m.name);
  m.dlc = c.integer<int>("BO_ " + m.name);
  if (m.dlc < 0 || m.dlc > 8)
    c.fail("BO_ " + m.name, "dlc " + std::to_string(m.dlc) + " is not 0..8");
  return m;  // the sender is not needed
}

DbcSignal parse_signal(Cursor& c, int line, const std::string& file,
                       std::vector<std::string>& notes) {
  DbcSignal s;
  s.line = line;
  s.name = std::string(c.identifier("SG_"));
  const std::string key = "SG_ " + s.name;
  if (c.peek() != ':') {
    const std::string_view mux = c.identifier(key);
    if (mux == "M") {
      notes.push_back(file + ":" + std::to_string(line) + ": " + key +
                      ": multiplexor kept as a plain signal (multiplexing is not supported)");
    } else if (mux.size() >= 2 && mux[0] == 'm') {
      s.multiplexed = true;
      notes.push_back(file + ":" + std::to_string(line) + ": " + key +
                      ": multiplexed signal ignored (multiplexing is not supported)");
    } else {
      c.fail(key, "expected ':' or a multiplexer indicator (M, mN)");
    }
  }
  c.expect(':', key);
  s.start_bit = c.integer<int>(key);
  c.expect('|', key);
  s.length = c.integer<int>(key);
  c.expect('@', key);
  if (c.try_char('1'))
    s.byte_order = ByteOrder::little;
  else if (c.try_char('0'))
    s.byte_order = ByteOrder::big;
  else
    c.fail(key, "byte order after '@' must be 1 (Intel) or 0 (Motorola)");
  if (c.try_char('+'))
    s.is_signed = false;
  else if (c.try_char('-'))
    s.is_signed = true;
  else
    c.fail(key, "sign must be '+' or '-'");
  c.expect('(', key);
  s.factor = c.number(key);
  c.expect(',', key);
  s.offset = c.number(key);
  c.expect(')', key);
  c.expect('[', key);
  c.number(key);
  c.expect('|', key);
  c.number(key);
  c.expect(']', key);
  s.unit = c.quoted(key);
  // Receivers follow; not needed.
  CanSignalSpec probe;
  probe.start_bit = s.start_bit;
  probe.length = s.length;
  probe.byte_order = s.byte_order;
  probe.scale = s.factor;
  probe.offset = s.offset;
  if (auto ok = validate_signal(probe); !ok) c.fail(key, ok.error().message);
  return s;
}

std::string lower(std::string_view s) {
  std::string out(s);
  for (char& ch : out) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  return out;
}

}  // namespace

DbcFile parse_dbc(std::string_view text, const std::string& source_name) {
  DbcFile out;
  int line_no = 0;
  DbcMessage* current = nullptr;
  size_t pos = 0;
  while (pos <= text.size()) {
    size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    std::string_view line = text.substr(pos, end - pos);
    pos = end + 1;
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    Cursor c(line, source_name, line_no);
    if (c.at_end()) continue;
    const size_t first = line.find_first_not_of(" \t");
    const std::string_view rest = line.substr(first);
    auto starts = [&](std::string_view kw) {
      return rest.size() > kw.size() && rest.substr(0, kw.size()) == kw &&
             (rest[kw.size()] == ' ' || rest[kw.size()] == '\t');
    };
    if (starts("BO_")) {
      Cursor m(rest.substr(3), source_name, line_no);
      out.messages.push_back(parse_message(m, line_no));
      current = &out.messages.back();
    } else if (starts("SG_")) {
      if (!current) throw LocatedError(source_name, line_no, "SG_", "signal outside a BO_ message");
      Cursor s(rest.substr(3), source_name, line_no);
      current->signals.push_back(parse_signal(s, line_no, source_name, out.notes));
    } else if (line[0] != ' ' && line[0] != '\t') {
      current = nullptr;  // any other top-level statement ends the message's signal list
    }
  }
  return out;
}

std::vector<CanSignalSpec> dbc_signals(const DbcFile& dbc, const std::string& source_name,
                                       const std::map<std::string, Quantity>& names) {
  std::vector<CanSignalSpec> out;
  std::bitset<kQuantityCount> seen;
  for (const DbcMessage& m : dbc.messages) {
    for (const DbcSignal& s : m.signals) {
      std::optional<Quantity> q;
      if (auto it = names.find(s.name); it != names.end())
        q = it->second;
      else
        q = quantity_from_string(lower(s.name));
      if (!q) continue;
      const std::string key = "SG_ " + s.name;
      if (s.multiplexed) {
        throw LocatedError(source_name, s.line, key,
                           "multiplexed signal cannot supply " + std::string(to_string(*q)));
      }
      if (seen[static_cast<size_t>(*q)]) {
        throw LocatedError(source_name, s.line, key,
                           "a second signal for quantity " + std::string(to_string(*q)));
      }
      seen.set(static_cast<size_t>(*q));
      CanSignalSpec spec;
      spec.quantity = *q;
      spec.frame_id = m.id;
      spec.extended = m.extended;
      spec.start_bit = s.start_bit;
      spec.length = s.length;
      spec.byte_order = s.byte_order;
      spec.is_signed = s.is_signed;
      spec.scale = s.factor;
      spec.offset = s.offset;
      if (signal_bytes_needed(spec) > m.dlc) {
        throw LocatedError(source_name, s.line, key,
                           "signal needs " + std::to_string(signal_bytes_needed(spec)) +
                               " bytes but " + m.name + " has dlc " + std::to_string(m.dlc));
      }
      out.push_back(spec);
    }
  }
  return out;
}

}  // namespace calstand::protocol
