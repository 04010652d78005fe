#include "config/toml_reader.hpp"

#include <cmath>

#include "config/toml_prescan.hpp"

namespace calstand::config {

namespace {
const char* type_name(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::table:
      return "a table";
    case toml::node_type::array:
      return "an array";
    case toml::node_type::string:
      return "a string";
    case toml::node_type::integer:
      return "an integer";
    case toml::node_type::floating_point:
      return "a number";
    case toml::node_type::boolean:
      return "a boolean";
    default:
      return "a date or time";
  }
}
}  // namespace

int line_of(const toml::node& node) { return static_cast<int>(node.source().begin.line); }

toml::table parse_toml(std::string_view text, const std::string& source_name) {
  if (auto hazard = toml_unicode_hazard(text, source_name)) throw *hazard;
  try {
    return toml::parse(text, source_name);
  } catch (const toml::parse_error& e) {
    throw LocatedError(source_name, static_cast<int>(e.source().begin.line), "",
                       "TOML syntax: " + std::string(e.description()));
  }
}

TomlTable::TomlTable(const toml::table& table, std::string path, std::string source_name)
    : table_(&table), path_(std::move(path)), source_(std::move(source_name)) {}

int TomlTable::line() const { return config::line_of(*table_); }

int TomlTable::line_of(std::string_view key) const {
  if (const toml::node* n = table_->get(key)) return config::line_of(*n);
  return line();
}

std::string TomlTable::key_path(std::string_view key) const {
  if (path_.empty()) return std::string(key);
  if (key.empty()) return path_;
  return path_ + "." + std::string(key);
}

void TomlTable::fail(std::string_view key, const std::string& what) const {
  throw LocatedError(source_, line_of(key), key_path(key), what);
}

const toml::node* TomlTable::get(std::string_view key) {
  read_.insert(std::string(key));
  return table_->get(key);
}

const toml::node* TomlTable::node(std::string_view key) { return get(key); }

std::optional<double> TomlTable::number(std::string_view key) {
  const toml::node* n = get(key);
  if (!n) return std::nullopt;
  double v = 0;
  if (auto i = n->as_integer()) {
    v = static_cast<double>(i->get());
  } else if (auto f = n->as_floating_point()) {
    v = f->get();
  } else {
    fail(key, std::string("expected a number, got ") + type_name(*n));
  }
  if (!std::isfinite(v)) fail(key, "must be a finite number");
  return v;
}

std::optional<int64_t> TomlTable::integer(std::string_view key) {
  const toml::node* n = get(key);
  if (!n) return std::nullopt;
  if (auto i = n->as_integer()) return i->get();
  if (auto f = n->as_floating_point()) {
    // 500.0 for an integer key is a harmless habit; 0.5 is not.
    if (std::floor(f->get()) == f->get() && std::abs(f->get()) < 9.0e15)
      return static_cast<int64_t>(f->get());
  }
  fail(key, std::string("expected an integer, got ") + type_name(*n));
}

std::optional<int64_t> TomlTable::integer_in(std::string_view key, int64_t lo, int64_t hi) {
  auto v = integer(key);
  if (v && (*v < lo || *v > hi))
    fail(key, std::to_string(*v) + " is outside " + std::to_string(lo) + ".." + std::to_string(hi));
  return v;
}

std::optional<std::string> TomlTable::string(std::string_view key) {
  const toml::node* n = get(key);
  if (!n) return std::nullopt;
  if (auto s = n->as_string()) return s->get();
  fail(key, std::string("expected a string, got ") + type_name(*n));
}

std::optional<bool> TomlTable::boolean(std::string_view key) {
  const toml::node* n = get(key);
  if (!n) return std::nullopt;
  if (auto b = n->as_boolean()) return b->get();
  fail(key, std::string("expected true or false, got ") + type_name(*n));
}

std::optional<std::vector<double>> TomlTable::numbers(std::string_view key) {
  const toml::node* n = get(key);
  if (!n) return std::nullopt;
  const toml::array* a = n->as_array();
  if (!a) fail(key, std::string("expected an array of numbers, got ") + type_name(*n));
  std::vector<double> out;
  for (const toml::node& e : *a) {
    if (auto i = e.as_integer()) {
      out.push_back(static_cast<double>(i->get()));
    } else if (auto f = e.as_floating_point()) {
      if (!std::isfinite(f->get()))
        throw LocatedError(source_, config::line_of(e), key_path(key), "must be finite numbers");
      out.push_back(f->get());
    } else {
      throw LocatedError(source_, config::line_of(e), key_path(key),
                         std::string("expected numbers, found ") + type_name(e));
    }
  }
  return out;
}

std::optional<std::vector<std::string>> TomlTable::strings(std::string_view key) {
  const toml::node* n = get(key);
  if (!n) return std::nullopt;
  const toml::array* a = n->as_array();
  if (!a) fail(key, std::string("expected an array of strings, got ") + type_name(*n));
  std::vector<std::string> out;
  for (const toml::node& e : *a) {
    if (auto s = e.as_string()) {
      out.push_back(s->get());
    } else {
      throw LocatedError(source_, config::line_of(e), key_path(key),
                         std::string("expected strings, found ") + type_name(e));
    }
  }
  return out;
}

std::optional<TomlTable> TomlTable::table(std::string_view key) {
  const toml::node* n = get(key);
  if (!n) return std::nullopt;
  if (auto t = n->as_table()) return TomlTable(*t, key_path(key), source_);
  fail(key, std::string("expected a table, got ") + type_name(*n));
}

std::vector<TomlTable> TomlTable::tables(std::string_view key) {
  std::vector<TomlTable> out;
  const toml::node* n = get(key);
  if (!n) return out;
  const toml::array* a = n->as_array();
  if (!a)
    fail(key, std::string("expected an array of tables ([[") + key_path(key) + "]]), got " +
                  type_name(*n));
  for (const toml::node& e : *a) {
    const toml::table* t = e.as_table();
    if (!t)
      throw LocatedError(source_, config::line_of(e), key_path(key),
                         std::string("expected tables, found ") + type_name(e));
    out.emplace_back(*t, key_path(key), source_);
  }
  return out;
}

double TomlTable::required_number(std::string_view key) {
  if (auto v = number(key)) return *v;
  fail(key, "is required");
}

int64_t TomlTable::required_integer(std::string_view key) {
  if (auto v = integer(key)) return *v;
  fail(key, "is required");
}

std::string TomlTable::required_string(std::string_view key) {
  if (auto v = string(key)) return *v;
  fail(key, "is required");
}

std::vector<std::string> TomlTable::keys() const {
  std::vector<std::string> out;
  for (auto&& [k, v] : *table_) out.emplace_back(k.str());
  return out;
}

void TomlTable::finish() const {
  for (auto&& [k, v] : *table_) {
    if (!read_.count(std::string(k.str()))) {
      throw LocatedError(source_, config::line_of(v), key_path(k.str()), "unknown key (a typo?)");
    }
  }
}

}  // namespace calstand::config
