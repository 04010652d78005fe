# standcal: one file per subcommand (cmd_*.cpp), registered in main.cpp.
file(GLOB _standcal_src CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/standcal/*.cpp)
add_executable(standcal ${_standcal_src})
target_link_libraries(standcal PRIVATE CLI11::CLI11 nlohmann_json::nlohmann_json)
if(CALSTAND_SANITIZE)
  # Numeric code (calstand_numeric_code() in the top-level CMakeLists.txt); only this target,
  # not the HTTP client in standctl/ below.
  target_compile_options(standcal PRIVATE -O1)
endif()

# A `standcal solve` is a few milliseconds of arithmetic; as a dynamically linked process it
# spent as long again in the loader (libstdc++, libtomlplusplus, libm, libc: relocations and
# the page faults of mapping them). So standcal is one static, non-PIE executable
# (docs/performance.md has the measurements): our own libraries as archives, libstdc++ and
# glibc static, toml++'s compiled part from static/toml_implementation.cpp. calstand_config
# and calstand_planning are linked by file, not as targets, so that their link interface
# (libtomlplusplus.so) stays out. Sanitizer builds cannot link statically: they keep the
# ordinary dynamic link, as does -DCALSTAND_STATIC_STANDCAL=OFF.
option(CALSTAND_STATIC_STANDCAL "Link standcal as one static executable" ON)
if(CALSTAND_STATIC_STANDCAL AND NOT CALSTAND_SANITIZE)
  target_sources(standcal PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/standcal/static/toml_implementation.cpp)
  target_compile_options(standcal PRIVATE
    $<TARGET_PROPERTY:PkgConfig::TOMLPP,INTERFACE_COMPILE_OPTIONS>)
  target_include_directories(standcal PRIVATE
    $<TARGET_PROPERTY:PkgConfig::TOMLPP,INTERFACE_INCLUDE_DIRECTORIES>)
  add_dependencies(standcal calstand_planning calstand_config)
  target_link_libraries(standcal PRIVATE $<TARGET_FILE:calstand_planning>
    $<TARGET_FILE:calstand_config> calstand_noise calstand_formats calstand_calibration
    calstand_protocol calstand_common)
  target_link_options(standcal PRIVATE -static)
else()
  target_link_libraries(standcal PRIVATE calstand_calibration calstand_noise calstand_formats
    calstand_config calstand_planning calstand_common)
endif()
install(TARGETS standcal RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# standcal history: the lab database needs libpq, which cannot be linked statically, so it is
# a program of its own that `standcal history` runs (standcal/cmd_history.cpp).
set(CALSTAND_LIBEXEC_DIR ${CMAKE_INSTALL_FULL_LIBEXECDIR}/calstand)
target_compile_definitions(standcal PRIVATE CALSTAND_LIBEXEC_DIR="${CALSTAND_LIBEXEC_DIR}")
file(GLOB _history_src CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/standcal/history/*.cpp)
add_executable(standcal-history ${_history_src} ${CMAKE_CURRENT_SOURCE_DIR}/standcal/svg_plot.cpp)
target_link_libraries(standcal-history PRIVATE calstand_lab calstand_common CLI11::CLI11
  nlohmann_json::nlohmann_json)
install(TARGETS standcal-history RUNTIME DESTINATION ${CMAKE_INSTALL_LIBEXECDIR}/calstand)
# Only the lab database's sessions (plain tree) run `standcal history`.
calstand_not_in_sanitizer_tree(standcal-history)
if(NOT CALSTAND_SANITIZE)
  add_dependencies(standcal standcal-history)
endif()

add_subdirectory(standctl)
