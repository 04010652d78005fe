# The HTTP API (api/, api/server/) and standctl (tools/standctl/; test_standctl.cpp runs the
# executable): units, the server over real sockets, strict bodies, slots and the refusal log.
calstand_test(test_api
  SOURCES test_http_units.cpp test_http_server.cpp test_standctl.cpp test_http_hardening.cpp
          test_standctl_output.cpp
  DEPS calstand_http calstand_standctl)
add_dependencies(test_api standctl)
