#pragma once
// The lab database's schema (docs/lab-database.md) and how standd brings a database to it.
//
// Versions are numbered; `schema_version` holds the one a database is at. migrate() runs every
// step above it, in order, in one transaction under an advisory lock: two stands starting
// against an empty database at the same moment must not both create the tables, and a step
// that fails leaves the database at the version it had. A database at a newer version than
// this program knows is left alone and is an error: an older standd must not write rows whose
// meaning a newer schema changed.
//
// A database without schema_version is created at the current version directly.
//   1  calstand_sessions (without software_version, config_hash) and calstand_positions:
//      the first development schema
//   2  calstand_sessions.software_version and .config_hash; indexes for the history queries

#include "common/result.hpp"
#include "lab/pg_connection.hpp"

namespace calstand::lab {

constexpr int kSchemaVersion = 2;

// The version the database is at after it; an error leaves it as it was.
Result<int> migrate(PgConnection& db);

}  // namespace calstand::lab
