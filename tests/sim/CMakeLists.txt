calstand_numeric_code()  # -O1 in the sanitizer tree (top-level CMakeLists.txt)
# sim_stand's tests: unit tests of its pieces (GoogleTest), and process-level acceptance
# tests that run the real binary against mbpoll, python-can and a byte capture of the pty.
calstand_test(test_sim
  SOURCES test_sim_config.cpp test_axis_model.cpp test_imu_model.cpp test_imu_stream.cpp
          test_register_bank.cpp test_truth.cpp test_sim_core.cpp
  DEPS calstand_sim)

# Acceptance through the real protocols: mbpoll (TCP and RTU on the pty), python-can's slcan
# interface, raw sockets and pty captures. Debian's /usr/bin/python3 has numpy and python-can.
find_program(CALSTAND_MBPOLL mbpoll)
set(_sim_cases mbpoll_tcp mbpoll_rtu slcan_truth determinism fault_modbus_timeout
  fault_modbus_exception fault_drop_after_requests fault_drop_every fault_mid_move
  fault_never_in_position fault_heartbeat fault_can_loss fault_can_corrupt fault_imu_stall
  sigterm_and_links bad_config serial_truth socketcan_unavailable delivery_period)
foreach(_case ${_sim_cases})
  add_test(NAME sim_accept_${_case}
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/sim_acceptance.py
            --sim $<TARGET_FILE:sim_stand> --source ${PROJECT_SOURCE_DIR} ${_case})
  set_tests_properties(sim_accept_${_case} PROPERTIES TIMEOUT 60 LABELS "sim;acceptance")
endforeach()
