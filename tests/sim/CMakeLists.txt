# sim_stand's tests: unit tests of its pieces (GoogleTest), and process-level acceptance
# tests that run the real binary against mbpoll, python-can and a byte capture of the pty.
calstand_test(test_sim
  SOURCES test_sim_config.cpp test_axis_model.cpp test_imu_model.cpp test_imu_stream.cpp
          test_register_bank.cpp test_truth.cpp
  DEPS calstand_sim)
