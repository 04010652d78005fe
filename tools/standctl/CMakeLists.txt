# standctl: the operator's client. It links the client side of the API (api/), never the
# HTTP server.
file(GLOB _standctl_lib CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM _standctl_lib ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
add_library(calstand_standctl STATIC ${_standctl_lib})
target_include_directories(calstand_standctl PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(calstand_standctl PUBLIC calstand_api calstand_config
  calstand_serial_port_list Boost::boost nlohmann_json::nlohmann_json CLI11::CLI11
  PkgConfig::TOMLPP)
target_compile_definitions(calstand_standctl PUBLIC BOOST_BEAST_USE_STD_STRING_VIEW)

add_executable(standctl main.cpp)
target_link_libraries(standctl PRIVATE calstand_standctl)
install(TARGETS standctl RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
calstand_pch(calstand_standctl <nlohmann/json.hpp>)
