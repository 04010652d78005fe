# standd's engine against in-process fakes (no sockets), and the real binaries end to end.
# The engine, storage, the live Kalman estimate with [stop_early], the motion envelope and
# latched faults, disk full and damaged records, the early-stop rule and the adaptive dwell,
# the lab outbox: one executable.
calstand_test(test_daemon
  SOURCES test_session_engine.cpp test_storage.cpp test_session_live.cpp test_stand_safety.cpp
          test_storage_faults.cpp test_plans_api.cpp test_stop_rule.cpp test_outbox.cpp
  DEPS calstand_daemon calstand_test_support calstand_http calstand_standctl calstand_planning
  RUNS standctl  # PlansApi.OverHttp… runs it against the in-process server
  SECONDS 10)

# The real standd against the real sim_stand (Modbus TCP / RTU on a pty, SLCAN on a pty),
# driven with curl: one ctest per case of e2e_standd.py.
if(TARGET standd AND TARGET sim_stand)
  set(_e2e_cases session_tcp session_rtu session_demo_both_triads kill9_resume
    sigterm_stops_table fault_axis fault_never_in_position fault_modbus_timeout
    fault_modbus_exception fault_drop_connection fault_can_loss fault_can_corrupt
    fault_imu_stall notify_watchdog bad_config probe envelope power_cycle backlog_probe
    heartbeat_on_command faults_12_steps designed_plan session_ftdi_bursts)
  foreach(_case ${_e2e_cases})
    add_test(NAME standd_e2e_${_case}
      COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/e2e_standd.py
              --standd $<TARGET_FILE:standd> --sim $<TARGET_FILE:sim_stand>
              --source ${PROJECT_SOURCE_DIR} ${_case})
    set_tests_properties(standd_e2e_${_case} PROPERTIES TIMEOUT 400 LABELS "daemon;e2e")
  endforeach()
  calstand_test_seconds(standd_e2e_designed_plan 161 standd_e2e_session_demo_both_triads 149
    standd_e2e_fault_modbus_timeout 50 standd_e2e_faults_12_steps 49 standd_e2e_kill9_resume 49
    standd_e2e_session_rtu 48 standd_e2e_session_tcp 48 standd_e2e_fault_can_loss 42
    standd_e2e_fault_can_corrupt 42 standd_e2e_fault_drop_connection 41
    standd_e2e_fault_modbus_exception 40 standd_e2e_power_cycle 39 standd_e2e_envelope 52
    standd_e2e_fault_imu_stall 15 standd_e2e_session_ftdi_bursts 51)
endif()

# Issue 6 and 10 acceptance: standd against a stand that is not sim_stand (a pymodbus table and
# a python-can SLCAN IMU over a socat pty, written from the contract in the script): the demo
# plan with 1 s dwells (about 90 s), and the motion envelope, latched faults, power cycle, one
# daemon per stand and the backlog probe. Python does the stand's work, so ASan adds little
# but time: plain build only (no_sanitize, and e2e like the sessions above).
if(TARGET standd AND TARGET standcal)
  foreach(_case demo envelope kill9_reset power_cycle one_daemon backlog_probe)
    if(_case STREQUAL "demo")
      set(_name standd_foreign_stand)
    else()
      set(_name standd_foreign_${_case})
    endif()
    add_test(NAME ${_name}
      COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/foreign_stand.py
              --standd $<TARGET_FILE:standd> --standcal $<TARGET_FILE:standcal>
              --source ${PROJECT_SOURCE_DIR} ${_case})
    set_tests_properties(${_name} PROPERTIES TIMEOUT 300 LABELS "daemon;e2e;no_sanitize")
  endforeach()
  calstand_test_seconds(standd_foreign_stand 98 standd_foreign_kill9_reset 55
    standd_foreign_envelope 52 standd_foreign_power_cycle 21 standd_foreign_one_daemon 21)
endif()

# scripts/demo's pass/fail (scripts/demo_report.py) on fabricated results inside and outside
# 4 sigma; the demo itself takes minutes and is not a ctest.
add_test(NAME demo_report
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_demo_report.py ${PROJECT_SOURCE_DIR})
set_tests_properties(demo_report PROPERTIES TIMEOUT 60 LABELS "daemon;no_sanitize")

# `systemd-analyze verify` on the unit, where the tool exists. The unit names /usr/sbin/standd,
# which a build tree does not have: the script verifies a copy whose ExecStart points at the
# built binary.
find_program(SYSTEMD_ANALYZE systemd-analyze)
if(SYSTEMD_ANALYZE AND TARGET standd)
  add_test(NAME systemd_unit_verify
    COMMAND ${PROJECT_SOURCE_DIR}/systemd/verify_unit.sh ${SYSTEMD_ANALYZE}
            ${PROJECT_SOURCE_DIR}/systemd/standd.service.in $<TARGET_FILE:standd>)
  set_tests_properties(systemd_unit_verify PROPERTIES LABELS "daemon;no_sanitize")
endif()

# Issue 11 acceptance: the real standd against sim_stand under a careless client (80 idle
# connections, 3,000 unauthenticated requests, oversized and absurd input), a loose umask, a
# full tmpfs (skipped, exit 77, where no tmpfs can be mounted), damaged records, a token file
# with blanks and tabs, and a config that can be read only once (a pipe).
if(TARGET standd AND TARGET sim_stand AND TARGET standctl)
  foreach(_case idle_connections unauth_log bad_input umask000 full_tmpfs damaged_records
      token_whitespace config_read_once)
    add_test(NAME standd_hardening_${_case}
      COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/e2e_hardening.py
              --standd $<TARGET_FILE:standd> --sim $<TARGET_FILE:sim_stand>
              --standctl $<TARGET_FILE:standctl> --source ${PROJECT_SOURCE_DIR} ${_case})
    set_tests_properties(standd_hardening_${_case} PROPERTIES TIMEOUT 120 SKIP_RETURN_CODE 77
      LABELS "daemon;e2e")
  endforeach()
  calstand_test_seconds(standd_hardening_full_tmpfs 21 standd_hardening_umask000 17)
endif()

# [daemon] log_format = "json" (issue 12): every line of standd's output is a JSON object,
# through a session against sim_stand, and at a startup failure; the default stays text.
if(TARGET standd AND TARGET sim_stand)
  foreach(_case session startup_error text)
    add_test(NAME standd_json_log_${_case}
      COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/e2e_json_log.py
              --standd $<TARGET_FILE:standd> --sim $<TARGET_FILE:sim_stand>
              --source ${PROJECT_SOURCE_DIR} ${_case})
    set_tests_properties(standd_json_log_${_case} PROPERTIES TIMEOUT 120 LABELS "daemon;e2e")
  endforeach()
endif()

# Issue 12: docs/openapi.yaml against the replies of a real session (standd on TCP with a
# token, sim_stand): every reply validated against the schema of its route and status.
if(TARGET standd AND TARGET sim_stand)
  add_test(NAME standd_e2e_openapi
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/e2e_openapi.py
            --standd $<TARGET_FILE:standd> --sim $<TARGET_FILE:sim_stand>
            --source ${PROJECT_SOURCE_DIR})
  set_tests_properties(standd_e2e_openapi PROPERTIES TIMEOUT 300 LABELS "daemon;e2e" COST 17)
endif()

# Issue 12, the live terminal: standctl calibrate --wait in a pseudo-terminal through a prompt
# step confirmed 75 s later, the raw event stream (ids, keepalive, Last-Event-ID replay), and
# standctl watch (a finished session; SIGINT while running). About two minutes.
if(TARGET standd AND TARGET sim_stand AND TARGET standctl)
  add_test(NAME standd_e2e_live_terminal
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/e2e_live_terminal.py
            --standd $<TARGET_FILE:standd> --sim $<TARGET_FILE:sim_stand>
            --standctl $<TARGET_FILE:standctl> --source ${PROJECT_SOURCE_DIR})
  set_tests_properties(standd_e2e_live_terminal PROPERTIES TIMEOUT 400 LABELS "daemon;e2e"
    COST 119)
endif()

# Issue 14, adaptive stopping: [stop_early] for both triads (the order-aware rule: each triad's
# steps run until it meets its targets) and dwell_target, the real standd against sim_stand.
# About two minutes each. `e2e_adaptive.py … measure` (not a ctest: ~7 minutes) measures the
# stand time saved (docs/plans.md, "Stopping early").
if(TARGET standd AND TARGET sim_stand AND TARGET standcal)
  foreach(_case stop_early_both adaptive_dwell)
    add_test(NAME standd_e2e_adaptive_${_case}
      COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/e2e_adaptive.py
              --standd $<TARGET_FILE:standd> --sim $<TARGET_FILE:sim_stand>
              --standcal $<TARGET_FILE:standcal> --source ${PROJECT_SOURCE_DIR} ${_case})
    set_tests_properties(standd_e2e_adaptive_${_case} PROPERTIES TIMEOUT 400 LABELS "daemon;e2e")
  endforeach()
  calstand_test_seconds(standd_e2e_adaptive_stop_early_both 127 standd_e2e_adaptive_adaptive_dwell 54)
endif()
