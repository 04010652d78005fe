# systemd units (owned by the daemon issue): the service, its user and its directories,
# installed where Debian's systemd looks for packaged units; the example config goes to
# /etc/standd only as an example (an existing standd.toml is never overwritten by install).
install(FILES standd.service DESTINATION lib/systemd/system)
install(FILES standd.sysusers DESTINATION lib/sysusers.d RENAME standd.conf)
install(FILES standd.tmpfiles DESTINATION lib/tmpfiles.d RENAME standd.conf)
install(FILES ${PROJECT_SOURCE_DIR}/config/standd.example.toml
        DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/calstand)
install(FILES ${PROJECT_SOURCE_DIR}/config/standd.example.toml
        DESTINATION ${CMAKE_INSTALL_SYSCONFDIR}/standd RENAME standd.toml.example)
if(EXISTS ${PROJECT_SOURCE_DIR}/docs/operations.md)
  install(FILES ${PROJECT_SOURCE_DIR}/docs/operations.md DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/calstand)
endif()

# The `systemd-analyze verify` test is registered in tests/daemon/CMakeLists.txt (tests must
# be added after enable_testing()).
