# The lab database (docs/lab-database.md): libpq connection with bounded waits, the schema and
# its migrations, the idempotent upsert of a session, the history query of standcal history.
calstand_library(calstand_lab DEPS calstand_common PkgConfig::LIBPQ nlohmann_json::nlohmann_json)
