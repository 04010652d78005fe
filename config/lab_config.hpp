#pragma once
// [lab] of standd.toml: the lab database (docs/lab-database.md), a PostgreSQL server that
// every stand of a lab sends its finished sessions to. Optional: without `database` standd
// sends nothing and nothing else changes.
//
// The password never sits in standd.toml (the file is hashed into every record and copied
// around with the sessions): `database` is refused when its URI carries one, and it comes from
// `password_file` (a file holding only the password) or libpq's own PGPASSFILE / ~/.pgpass.
// Only the shape of the URI is checked here (config/ does not link libpq); standd parses it
// with libpq at startup and reports a problem at the key's line (`database_line`).

#include <cstdint>
#include <string>

namespace calstand::config {

class TomlTable;

struct LabConfig {
  std::string database;  // "postgresql://user@host:port/db"; "" = no lab database
  int database_line = 0;
  std::string password_file;  // "" = libpq's PGPASSFILE or ~/.pgpass
  int password_file_line = 0;
  // Every libpq call of the delivery thread is bounded by these: a database that is down or
  // slow costs the outbox some time, never a session.
  int64_t connect_timeout_s = 5;
  int64_t statement_timeout_ms = 10000;

  bool enabled() const { return !database.empty(); }
};

// Reads [lab] of the root table into `lab`; LocatedError on a bad key or value.
void read_lab(TomlTable& root, LabConfig& lab);

}  // namespace calstand::config
