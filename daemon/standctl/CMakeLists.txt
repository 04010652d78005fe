# standctl: the operator's client of standd's API (SPEC §7). The client library is separate
# so that tests drive the same code the executable runs.
file(GLOB _standctl_lib CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM _standctl_lib ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
add_library(calstand_standctl STATIC ${_standctl_lib})
target_include_directories(calstand_standctl PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(calstand_standctl PUBLIC calstand_http calstand_config CLI11::CLI11 PkgConfig::SERIALPORT PkgConfig::TOMLPP)

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
  add_executable(standctl main.cpp)
  target_link_libraries(standctl PRIVATE calstand_standctl)
  install(TARGETS standctl RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
