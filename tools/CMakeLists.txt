# standcal: one file per subcommand (cmd_*.cpp), registered in main.cpp.
file(GLOB _standcal_src CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/standcal/*.cpp)
add_executable(standcal ${_standcal_src})
target_link_libraries(standcal PRIVATE calstand_calibration calstand_noise calstand_formats
  calstand_config calstand_plans CLI11::CLI11 nlohmann_json::nlohmann_json)
install(TARGETS standcal RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
