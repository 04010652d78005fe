add_subdirectory(serial_port_list)
calstand_library(calstand_drivers DEPS calstand_protocol calstand_config
  calstand_serial_port_list Boost::boost PkgConfig::MODBUS PkgConfig::SERIALPORT spdlog::spdlog
  Threads::Threads nlohmann_json::nlohmann_json)
