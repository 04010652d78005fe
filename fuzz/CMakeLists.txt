# libFuzzer targets for the byte-level parsers (clang only: -DCALSTAND_FUZZ=ON with
# CMAKE_CXX_COMPILER=clang++). The protocol sources are compiled into each target with the
# fuzzer's coverage instrumentation and ASan/UBSan. How to run them: docs/protocols.md.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "CALSTAND_FUZZ needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++")
endif()
file(GLOB _protocol_src CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/protocol/*.cpp)
foreach(name fuzz_slcan fuzz_serial_frame fuzz_dbc fuzz_can_signal)
  add_executable(${name} ${name}.cpp ${_protocol_src})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined
    -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g -O1)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
endforeach()
