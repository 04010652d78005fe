#pragma once
// Located, typo-proof reading of TOML tables (toml++), shared by the standd.toml loader and
// the plan parser (plans/ parses strings only; this header does no I/O either).
//
// A TomlTable wraps one toml::table of a parsed document, knows its dotted key path
// ("table.axis.target") and the source name, and remembers which keys were read. Every
// problem becomes a calstand::LocatedError "FILE:LINE: key: what is wrong" with the line of the
// offending value (or of the table when a key is missing). finish() reports the first key that
// nobody read: a typo in a config must not be silently ignored.
//
// Numbers: a TOML integer is accepted where a real number is expected ("axis = [0, 0, 1]").

#include <toml++/toml.h>

#include <cstdint>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "common/located_error.hpp"

namespace calstand::config {

// Parses TOML text; a syntax error becomes a LocatedError with toml++'s line and message.
// Text that would reach toml++ 3.3's undefined behaviour is refused first (toml_prescan.hpp).
toml::table parse_toml(std::string_view text, const std::string& source_name);

class TomlTable {
 public:
  TomlTable(const toml::table& table, std::string path, std::string source_name);

  const std::string& path() const { return path_; }
  const std::string& source_name() const { return source_; }
  int line() const;                         // where the table starts (0 if unknown)
  int line_of(std::string_view key) const;  // the value's line, else the table's
  std::string key_path(std::string_view key) const;
  bool has(std::string_view key) const { return table_->contains(key); }

  [[noreturn]] void fail(std::string_view key, const std::string& what) const;

  // Optional values: nullopt when absent, LocatedError when of the wrong type.
  std::optional<double> number(std::string_view key);
  std::optional<int64_t> integer(std::string_view key);
  std::optional<std::string> string(std::string_view key);
  std::optional<bool> boolean(std::string_view key);
  std::optional<std::vector<double>> numbers(std::string_view key);
  std::optional<std::vector<std::string>> strings(std::string_view key);
  std::optional<TomlTable> table(std::string_view key);
  // An array of tables ([[step]]) or an inline array of inline tables; empty when absent.
  std::vector<TomlTable> tables(std::string_view key);

  // Required values: LocatedError naming the key when absent.
  double required_number(std::string_view key);
  int64_t required_integer(std::string_view key);
  std::string required_string(std::string_view key);

  // Range-checked integer in [lo, hi].
  std::optional<int64_t> integer_in(std::string_view key, int64_t lo, int64_t hi);

  // The raw node (marks the key as read); nullptr when absent.
  const toml::node* node(std::string_view key);
  // Marks a key as handled elsewhere (the [sim] section, say).
  void ignore(std::string_view key) { read_.insert(std::string(key)); }
  // Key names present in the table, in document order.
  std::vector<std::string> keys() const;

  // LocatedError for the first key that was never read.
  void finish() const;

 private:
  const toml::node* get(std::string_view key);
  const toml::table* table_;
  std::string path_;
  std::string source_;
  std::set<std::string> read_;
};

int line_of(const toml::node& node);

}  // namespace calstand::config
