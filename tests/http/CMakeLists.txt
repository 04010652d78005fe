# The HTTP API (api/, api/server/) and standctl (tools/standctl/; test_standctl.cpp runs the
# executable): units, the server over real sockets, strict bodies, slots and the refusal log.
calstand_test(test_api
  SOURCES test_http_units.cpp test_http_server.cpp test_standctl.cpp test_http_hardening.cpp
          test_openapi.cpp
          test_static_files.cpp
          test_standctl_output.cpp
  DEPS calstand_http calstand_standctl RUNS standctl)

# Issue 13 acceptance: the dashboard in headless Chromium (chromium, chromium-driver,
# python3-selenium) against the real standd on TCP with a token and sim_stand: sign-in, a plan
# with a prompt to `done`, the page's values against the API's, no SEVERE console message, the
# page at phone width; screenshots under build/test-artifacts/.
if(TARGET standd AND TARGET sim_stand)
  add_test(NAME dashboard_browser
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/browser_dashboard.py
            --standd $<TARGET_FILE:standd> --sim $<TARGET_FILE:sim_stand>
            --source ${PROJECT_SOURCE_DIR} --artifacts ${PROJECT_BINARY_DIR}/test-artifacts)
  set_tests_properties(dashboard_browser PROPERTIES TIMEOUT 300 LABELS "e2e;browser" COST 48
    SKIP_RETURN_CODE 77)
endif()
