# The drivers against real peers on ptys and TCP (libmodbus servers, SLCAN and serial
# writers), SocketCAN where the kernel has it.
calstand_test(test_drivers
  SOURCES test_modbus_table.cpp test_slcan_imu.cpp test_serial_imu.cpp test_chunk_stamper.cpp
          test_socketcan.cpp test_probe.cpp test_hardware_examples.cpp test_serial_port.cpp
          test_stream_recovery.cpp
  DEPS calstand_drivers calstand_config)
# Not a test: measures SlcanImu's CPU share while acquiring (docs/performance.md).
add_executable(measure_slcan_acquisition measure_slcan_acquisition.cpp)
target_link_libraries(measure_slcan_acquisition PRIVATE calstand_drivers)
