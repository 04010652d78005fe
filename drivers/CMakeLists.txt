calstand_library(calstand_drivers DEPS calstand_protocol calstand_config Boost::boost
  PkgConfig::MODBUS PkgConfig::SERIALPORT spdlog::spdlog Threads::Threads
  nlohmann_json::nlohmann_json)
