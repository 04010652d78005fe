# libFuzzer targets for the byte-level parsers (clang only: -DCALSTAND_FUZZ=ON with
# CMAKE_CXX_COMPILER=clang++). The sources under test are compiled into each target with the
# fuzzer's coverage instrumentation and ASan/UBSan. How to run them: docs/protocols.md.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "CALSTAND_FUZZ needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++")
endif()
set(_fuzz_flags -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined
  -fno-omit-frame-pointer -g -O1)
file(GLOB _protocol_src CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/protocol/*.cpp)
foreach(name fuzz_slcan fuzz_serial_frame fuzz_dbc fuzz_can_signal)
  add_executable(${name} ${name}.cpp ${_protocol_src})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_options(${name} PRIVATE ${_fuzz_flags})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
endforeach()

# The HTTP request path of standd: Beast's parser (header-only, so instrumented), auth, the
# router and the JSON body checks, against a backend without hardware.
add_executable(fuzz_http_request fuzz_http_request.cpp
  ${PROJECT_SOURCE_DIR}/api/server/router.cpp ${PROJECT_SOURCE_DIR}/api/server/json_body.cpp
  ${PROJECT_SOURCE_DIR}/api/server/auth.cpp ${PROJECT_SOURCE_DIR}/common/safe_text.cpp)
target_include_directories(fuzz_http_request PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(fuzz_http_request PRIVATE BOOST_BEAST_USE_STD_STRING_VIEW)
target_compile_options(fuzz_http_request PRIVATE ${_fuzz_flags})
target_link_options(fuzz_http_request PRIVATE -fsanitize=fuzzer,address,undefined)
target_link_libraries(fuzz_http_request PRIVATE Boost::boost nlohmann_json::nlohmann_json
  spdlog::spdlog)

# The TOML readers: standd.toml and plans, with toml++ compiled in (header-only mode) so that
# its parser is instrumented as well.
add_executable(fuzz_plan_config fuzz_plan_config.cpp ${_protocol_src}
  ${PROJECT_SOURCE_DIR}/config/load_config.cpp ${PROJECT_SOURCE_DIR}/config/toml_reader.cpp
  ${PROJECT_SOURCE_DIR}/config/read_text_file.cpp ${PROJECT_SOURCE_DIR}/common/read_file.cpp
  ${PROJECT_SOURCE_DIR}/common/format_number.cpp
  ${PROJECT_SOURCE_DIR}/config/axis_encoding.cpp
  ${PROJECT_SOURCE_DIR}/config/toml_prescan.cpp
  ${PROJECT_SOURCE_DIR}/planning/parse_plan.cpp ${PROJECT_SOURCE_DIR}/planning/validate_plan.cpp
  ${PROJECT_SOURCE_DIR}/planning/plan_limits.cpp ${PROJECT_SOURCE_DIR}/calibration/reference.cpp)
target_include_directories(fuzz_plan_config PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(fuzz_plan_config PRIVATE TOML_HEADER_ONLY=1
  CALSTAND_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_compile_options(fuzz_plan_config PRIVATE ${_fuzz_flags})
target_link_options(fuzz_plan_config PRIVATE -fsanitize=fuzzer,address,undefined)
target_link_libraries(fuzz_plan_config PRIVATE Eigen3::Eigen)
