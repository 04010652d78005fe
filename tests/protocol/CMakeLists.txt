# The pure codecs: SLCAN, CAN signals, DBC, register values, serial IMU frames.
calstand_test(test_protocol
  SOURCES test_slcan.cpp test_can_signal.cpp test_register_codec.cpp test_serial_frame.cpp
          test_dbc.cpp test_sample_assembler.cpp
  DEPS calstand_protocol)
