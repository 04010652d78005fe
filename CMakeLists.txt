cmake_minimum_required(VERSION 3.25)
project(calstand VERSION 0.1.0 LANGUAGES CXX)

# calstand: IMU calibration on a rotary test stand. See README.md and docs/architecture.md.

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "" FORCE)
endif()
# Line tables (-g1) instead of full debug info: backtraces and sanitizer reports keep file and
# line, and the template-heavy translation units (Beast, Eigen) compile ~40 % faster, which
# keeps CI's two builds inside its budget. Only CMake's own defaults are replaced: for a
# debugger pass e.g. -DCMAKE_CXX_FLAGS_DEBUG="-O0 -g".
if(CMAKE_CXX_FLAGS_RELWITHDEBINFO STREQUAL "-O2 -g -DNDEBUG")
  set(CMAKE_CXX_FLAGS_RELWITHDEBINFO "-O2 -g1 -DNDEBUG" CACHE STRING "" FORCE)
endif()
if(CMAKE_CXX_FLAGS_DEBUG STREQUAL "-g")
  set(CMAKE_CXX_FLAGS_DEBUG "-O0 -g1" CACHE STRING "" FORCE)
endif()

option(CALSTAND_WERROR "Treat warnings as errors" OFF)
option(CALSTAND_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(CALSTAND_BENCH "Build the benchmarks in bench/" ON)
option(CALSTAND_TESTS "Build and register the tests (ctest)" ON)
# OFF keeps the process-level tests (sessions against sim_stand, the Python peers, the package)
# and the GoogleTest executables marked UNSANITIZED, and leaves out the others and the fakes
# they link: scripts/test runs those in the sanitizer tree only (docs/development.md, "What a
# test run costs").
option(CALSTAND_UNIT_TESTS
  "With CALSTAND_TESTS: build and register the in-process GoogleTest executables" ON)
option(CALSTAND_UNITY "Compile each target's sources as one unit (unity build)" ON)
# A whole target a unit by default: the cheapest cold build (docs/development.md has the
# figures); 4 makes an edit recompile a quarter of its target instead.
set(CALSTAND_UNITY_BATCH 0 CACHE STRING "Sources a unity unit holds (0: a whole target)")
# A precompiled header pays only where several units of a target share it: with a whole
# target a unit it is compiled once more for nothing (+30 s of CPU measured), so it defaults
# to off then.
if(CALSTAND_UNITY AND CALSTAND_UNITY_BATCH EQUAL 0)
  set(_calstand_pch_default OFF)
else()
  set(_calstand_pch_default ON)
endif()
option(CALSTAND_PCH "Precompile the heavy third-party headers (Beast, Eigen, JSON, spdlog)"
  ${_calstand_pch_default})
if(CALSTAND_UNITY)
  set(CMAKE_UNITY_BUILD ON)
  set(CMAKE_UNITY_BUILD_BATCH_SIZE ${CALSTAND_UNITY_BATCH})
endif()

# ccache when present: a rebuild after a branch switch or a clean is mostly cache hits.
find_program(CALSTAND_CCACHE ccache)
if(CALSTAND_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CALSTAND_CCACHE})
endif()
option(CALSTAND_FUZZ "Build libFuzzer targets (needs clang)" OFF)

add_compile_options(-Wall -Wextra -Wpedantic)
if(CALSTAND_WERROR)
  add_compile_options(-Werror)
endif()
if(CALSTAND_SANITIZE)
  # -Wno-maybe-uninitialized: with the instrumentation at -O1 (calstand_numeric_code below),
  # GCC 12 reports std::regex's and std::function's members as maybe uninitialized (a
  # documented class of false positives under sanitizers); the plain build keeps the warning.
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer
    -fno-sanitize-recover=undefined -Wno-maybe-uninitialized)
  # Executables not position-independent: a PIE test_daemon carries 2.5 million relative
  # relocations (the sanitizers' descriptors of every global and type), and the dynamic loader
  # applying them was half of the 0.33 s each of its tests spends starting up, 531 times a pass.
  add_link_options(-fsanitize=address,undefined -no-pie)
endif()

include(GNUInstallDirs)
find_package(PkgConfig REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Threads REQUIRED)
find_package(Boost 1.74 REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(spdlog REQUIRED)
find_package(CLI11 REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(FastFloat 3 REQUIRED)  # libfast-float-dev: positions.csv's numbers
if(CALSTAND_TESTS)
  find_package(GTest REQUIRED)
endif()
pkg_check_modules(MODBUS REQUIRED IMPORTED_TARGET libmodbus)
pkg_check_modules(SERIALPORT REQUIRED IMPORTED_TARGET libserialport)
pkg_check_modules(SYSTEMD REQUIRED IMPORTED_TARGET libsystemd)
pkg_check_modules(TOMLPP REQUIRED IMPORTED_TARGET tomlplusplus)
# The lab database (docs/lab-database.md): Debian's libpq-dev, a build dependency of standd.
pkg_check_modules(LIBPQ REQUIRED IMPORTED_TARGET libpq)

set(CALSTAND_PLANS_INSTALL_DIR ${CMAKE_INSTALL_FULL_DATADIR}/standd/plans)

# One library per module; sources are globbed so that a new file in a module needs no
# edit of a shared list. Each module's CMakeLists.txt names its dependencies.
function(calstand_library name)
  cmake_parse_arguments(ARG "" "" "DEPS" ${ARGN})
  file(GLOB _src CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
  if(_src)
    add_library(${name} STATIC ${_src})
    target_include_directories(${name} PUBLIC ${PROJECT_SOURCE_DIR})
    target_link_libraries(${name} PUBLIC ${ARG_DEPS})
  else()
    add_library(${name} INTERFACE)
    target_include_directories(${name} INTERFACE ${PROJECT_SOURCE_DIR})
    target_link_libraries(${name} INTERFACE ${ARG_DEPS})
  endif()
endfunction()

# The sanitizer tree is a Debug (-O0) build, but Eigen's expression templates at -O0 run 50–100×
# slower than optimised (a plan-design test: 5 s plain, 509 s): the directories of numeric
# code call this first, so that their targets build at -O1 there (what the ASan documentation
# recommends); the rest stays at -O0, cheaper to compile. docs/development.md has the figures.
macro(calstand_numeric_code)
  if(CALSTAND_SANITIZE)
    add_compile_options(-O1)
  endif()
endmacro()

# A program that no test of the sanitizer tree starts: built there only when asked for
# (`ninja -C build-asan TARGET`), not by default (docs/development.md, "The sanitizer pass").
function(calstand_not_in_sanitizer_tree target)
  if(CALSTAND_SANITIZE)
    set_target_properties(${target} PROPERTIES EXCLUDE_FROM_ALL ON)
  endif()
endfunction()

# Precompiled headers for a target whose units include the heavy header-only libraries: each
# such unit otherwise parses ~100k lines of Beast or Eigen before its own code
# (docs/development.md has the measurements). calstand_pch(TARGET HEADER…).
function(calstand_pch target)
  if(CALSTAND_PCH)
    target_precompile_headers(${target} PRIVATE ${ARGN})
  endif()
endfunction()
# ccache caches a unit built with a PCH only when GCC records the header in the preprocessed
# output; with it, rebuilds through ccache still hit.
if(CALSTAND_PCH AND CMAKE_CXX_COMPILER_LAUNCHER MATCHES "ccache" AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  add_compile_options(-fpch-preprocess)
endif()

# ctest starts the costliest tests first. A fresh clone has no Testing/Temporary/CTestCostData.txt,
# so the multi-process sessions (most of the suite's wall time, little of its CPU) carry their
# measured seconds as COST; otherwise they start in file order and the last one sets the wall
# time. calstand_test_seconds(NAME SECONDS [NAME SECONDS …]) in the directory of the tests.
function(calstand_test_seconds)
  set(_pairs ${ARGN})
  while(_pairs)
    list(POP_FRONT _pairs _name _seconds)
    set_tests_properties(${_name} PROPERTIES COST ${_seconds})
  endwhile()
endfunction()

# A GoogleTest executable registered with ctest: calstand_test(NAME SOURCES … DEPS …
# [RUNS PROGRAM…] [SECONDS S] [UNSANITIZED]); RUNS the programs its tests start (built first),
# SECONDS the COST of each of its tests. Without CALSTAND_UNIT_TESTS only the UNSANITIZED
# ones, which the sanitizer tree leaves out: long numeric runs whose code the sanitizer pass
# reaches through other tests (docs/development.md, "The sanitizer pass").
include(GoogleTest)
function(calstand_test name)
  cmake_parse_arguments(ARG "UNSANITIZED" "SECONDS" "SOURCES;DEPS;RUNS" ${ARGN})
  if(ARG_UNSANITIZED AND CALSTAND_SANITIZE)
    return()
  endif()
  if(NOT ARG_UNSANITIZED AND NOT CALSTAND_UNIT_TESTS)
    return()
  endif()
  add_executable(${name} ${ARG_SOURCES})
  if(ARG_RUNS)
    add_dependencies(${name} ${ARG_RUNS})
  endif()
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} GTest::gtest GTest::gtest_main GTest::gmock)
  # No PCH here: with GoogleTest precompiled, GCC 12 inlines the tests' std::string
  # concatenations differently and reports its known false -Warray-bounds on them.
  # Tests find checked-in data and the built binaries through these two paths.
  target_compile_definitions(${name} PRIVATE CALSTAND_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    CALSTAND_BINARY_DIR="${PROJECT_BINARY_DIR}")
  if(ARG_SECONDS)
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES COST ${ARG_SECONDS})
  else()
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
  endif()
endfunction()

add_subdirectory(common)
add_subdirectory(calibration)
add_subdirectory(calibration/noise)
add_subdirectory(protocol)
add_subdirectory(formats)
add_subdirectory(config)
add_subdirectory(planning)
add_subdirectory(plans)
add_subdirectory(drivers)
add_subdirectory(sim_stand)
add_subdirectory(session)
add_subdirectory(storage)
add_subdirectory(lab)
add_subdirectory(api)
add_subdirectory(daemon)
add_subdirectory(tools)
add_subdirectory(systemd)
add_subdirectory(packaging)
include(cmake/calstand_cpack.cmake)
add_subdirectory(www)

if(CALSTAND_TESTS)
  enable_testing()
  if(CALSTAND_UNIT_TESTS)
    add_subdirectory(test_support)
  endif()
  add_subdirectory(tests)
endif()
if(CALSTAND_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
if(CALSTAND_FUZZ)
  add_subdirectory(fuzz)
endif()
