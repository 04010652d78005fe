# Storage: the session database (SQLite), session directories, deferred writes, recovery
# after a crash and the free-space guard.
find_package(OpenSSL REQUIRED)  # SHA-256 of the config file for the session record
calstand_library(calstand_storage DEPS calstand_session calstand_common calstand_formats
  calstand_drivers SQLite::SQLite3 OpenSSL::Crypto spdlog::spdlog nlohmann_json::nlohmann_json)
calstand_pch(calstand_storage <nlohmann/json.hpp> <spdlog/spdlog.h>)
