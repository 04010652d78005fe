#include "config/lab_config.hpp"

#include <string_view>

#include "config/toml_reader.hpp"

namespace calstand::config {

namespace {

// The userinfo of a URI ("user:password@" before the host), empty when it has none.
std::string_view userinfo(std::string_view rest) {
  const auto end_of_authority = rest.find_first_of("/?");
  const std::string_view authority = rest.substr(0, end_of_authority);
  const auto at = authority.rfind('@');
  return at == std::string_view::npos ? std::string_view{} : authority.substr(0, at);
}

}  // namespace

void read_lab(TomlTable& root, LabConfig& lab) {
  auto t = root.table("lab");
  if (!t) return;
  if (auto db = t->string("database")) {
    lab.database_line = t->line_of("database");
    std::string_view rest = *db;
    bool uri = false;
    for (std::string_view scheme : {"postgresql://", "postgres://"}) {
      if (rest.substr(0, scheme.size()) == scheme) {
        rest.remove_prefix(scheme.size());
        uri = true;
        break;
      }
    }
    if (!uri)
      t->fail("database", "\"" + *db + "\": expected \"postgresql://USER@HOST:PORT/DATABASE\"");
    // standd.toml is hashed into every record and travels with the sessions: a password
    // there would be copied everywhere.
    if (userinfo(rest).find(':') != std::string_view::npos ||
        db->find("password=") != std::string::npos)
      t->fail("database",
              "holds a password: put it in lab.password_file or libpq's PGPASSFILE, never in "
              "standd.toml");
    lab.database = *db;
  }
  if (auto s = t->string("password_file")) {
    if (s->empty()) t->fail("password_file", "must not be empty (leave the key out instead)");
    lab.password_file = *s;
    lab.password_file_line = t->line_of("password_file");
  }
  if (auto v = t->integer_in("connect_timeout_s", 1, 60)) lab.connect_timeout_s = *v;
  if (auto v = t->integer_in("statement_timeout_ms", 100, 600000)) lab.statement_timeout_ms = *v;
  if (!lab.enabled() && t->has("password_file")) t->fail("password_file", "needs lab.database");
  t->finish();
}

}  // namespace calstand::config
