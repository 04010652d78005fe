# standd: the session engine, storage and safety (this folder), the HTTP layer (http/) and
# standctl (standctl/). calstand_daemon is everything of standd but main(), so that the tests
# drive the same engine against in-process fakes.
find_package(OpenSSL REQUIRED)  # SHA-256 of the config file for the session record
file(GLOB _daemon_src CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(FILTER _daemon_src EXCLUDE REGEX "/main\\.cpp$")
add_library(calstand_daemon STATIC ${_daemon_src})
target_include_directories(calstand_daemon PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(calstand_daemon PUBLIC calstand_common calstand_drivers calstand_calibration calstand_noise calstand_plans
  calstand_formats calstand_config SQLite::SQLite3 spdlog::spdlog nlohmann_json::nlohmann_json
  Boost::boost PkgConfig::SYSTEMD OpenSSL::Crypto Threads::Threads)
target_compile_definitions(calstand_daemon PRIVATE CALSTAND_VERSION="${PROJECT_VERSION}")

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/http/CMakeLists.txt)
  add_subdirectory(http)
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/standctl/CMakeLists.txt)
  add_subdirectory(standctl)
endif()

add_executable(standd ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
target_link_libraries(standd PRIVATE calstand_daemon calstand_http CLI11::CLI11)
install(TARGETS standd RUNTIME DESTINATION ${CMAKE_INSTALL_SBINDIR})
