# The lab database against a real PostgreSQL (a private cluster per case, as root: initdb runs
# as the postgres user; skipped with 77 where that cannot be), two stands with their standd.
if(TARGET standd AND TARGET sim_stand AND TARGET standcal)
  foreach(_case two_stands_outage wrong_password old_schema restart_resumes black_hole
      bad_config)
    add_test(NAME lab_e2e_${_case}
      COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/e2e_lab_database.py
              --standd $<TARGET_FILE:standd> --sim $<TARGET_FILE:sim_stand>
              --standcal $<TARGET_FILE:standcal> --source ${PROJECT_SOURCE_DIR} ${_case})
    set_tests_properties(lab_e2e_${_case} PROPERTIES TIMEOUT 400 SKIP_RETURN_CODE 77
      LABELS "daemon;e2e;lab")
  endforeach()
  calstand_test_seconds(lab_e2e_two_stands_outage 90 lab_e2e_black_hole 46 lab_e2e_restart_resumes 42
    lab_e2e_wrong_password 42 lab_e2e_old_schema 41)
endif()
