# standd's runtime: the table thread, the session runner, the IMU supervisor, the heartbeat and
# the backend that the HTTP server (api/server/) calls. calstand_daemon is everything of standd
# but main(), so that the tests drive the same engine against the fakes of test_support/.
file(GLOB _daemon_src CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(FILTER _daemon_src EXCLUDE REGEX "/main\\.cpp$")
add_library(calstand_daemon STATIC ${_daemon_src})
target_include_directories(calstand_daemon PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(calstand_daemon PUBLIC calstand_session calstand_storage calstand_http
  calstand_lab calstand_common calstand_drivers calstand_calibration calstand_noise calstand_planning
  calstand_formats calstand_config spdlog::spdlog nlohmann_json::nlohmann_json Boost::boost
  PkgConfig::SYSTEMD Threads::Threads)

add_executable(standd ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
target_link_libraries(standd PRIVATE calstand_daemon calstand_http CLI11::CLI11)
# The sanitizer pass starts no standd: its sessions run against the plain binary, the
# in-process tests link calstand_daemon.
calstand_not_in_sanitizer_tree(standd)
install(TARGETS standd RUNTIME DESTINATION ${CMAKE_INSTALL_SBINDIR})
calstand_pch(calstand_daemon <boost/asio/io_context.hpp> <boost/asio/steady_timer.hpp>
  <boost/asio/post.hpp> <spdlog/spdlog.h> <nlohmann/json.hpp>)
