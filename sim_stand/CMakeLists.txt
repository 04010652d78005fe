calstand_numeric_code()  # -O1 in the sanitizer tree (top-level CMakeLists.txt)
# sim_stand: the simulated table and IMU (docs/simulator.md). Its pieces form the library
# calstand_sim (for tests); main.cpp alone makes the executable.
file(GLOB _sim_src CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM _sim_src ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
add_library(calstand_sim STATIC ${_sim_src})
target_include_directories(calstand_sim PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(calstand_sim PUBLIC calstand_config calstand_calibration calstand_protocol
  calstand_common Eigen3::Eigen nlohmann_json::nlohmann_json PkgConfig::TOMLPP
  PkgConfig::MODBUS)

add_executable(sim_stand main.cpp)
target_link_libraries(sim_stand PRIVATE calstand_sim CLI11::CLI11)
install(TARGETS sim_stand RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
calstand_pch(calstand_sim <Eigen/Core> <nlohmann/json.hpp>)
