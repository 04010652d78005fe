# Tests of the HTTP API layer (api/, api/server/) and of standctl (tools/standctl/).
calstand_test(test_http_units SOURCES test_http_units.cpp DEPS calstand_http)
calstand_test(test_http_server SOURCES test_http_server.cpp DEPS calstand_http calstand_standctl)
calstand_test(test_standctl SOURCES test_standctl.cpp DEPS calstand_http calstand_standctl)
# test_standctl runs the standctl executable.
add_dependencies(test_standctl standctl)
# Issue 11: strict bodies, terminal-safe text, slot eviction policy, refusal log rate limit.
calstand_test(test_http_hardening SOURCES test_http_hardening.cpp DEPS calstand_http)
