# standd's engine against in-process fakes (no sockets), and the real binaries end to end.
calstand_test(test_daemon_engine SOURCES test_session_engine.cpp DEPS calstand_daemon calstand_plans)
calstand_test(test_daemon_storage SOURCES test_storage.cpp DEPS calstand_daemon)
