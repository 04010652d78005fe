# systemd units (owned by the daemon issue): the service, its user and its directories, under
# the prefix's lib/ (for the package, /usr/lib: where Debian's systemd looks for packaged
# units). The unit names paths of the install (ExecStart, Documentation): it is written at
# install time, from the prefix of that install (cmake/install_unit.cmake), so that it is right
# both for `cmake --install --prefix P` and for CPack, which installs under /usr whatever the
# tree was configured with.
install(CODE "
  set(CALSTAND_UNIT_IN \"${CMAKE_CURRENT_SOURCE_DIR}/standd.service.in\")
  set(CALSTAND_UNIT_STAGING \"${CMAKE_CURRENT_BINARY_DIR}/install-time\")
  set(CALSTAND_REL_SBINDIR \"${CMAKE_INSTALL_SBINDIR}\")
  set(CALSTAND_REL_DATADIR \"${CMAKE_INSTALL_DATADIR}\")
  set(CALSTAND_REL_SYSCONFDIR \"${CMAKE_INSTALL_SYSCONFDIR}\")
  include(\"${PROJECT_SOURCE_DIR}/cmake/install_unit.cmake\")
")
# These two name only fixed system paths (/var/lib/standd, /run/standd, /etc/standd).
install(FILES standd.sysusers DESTINATION lib/sysusers.d RENAME standd.conf)
install(FILES standd.tmpfiles DESTINATION lib/tmpfiles.d RENAME standd.conf)

# The `systemd-analyze verify` test is registered in tests/daemon/CMakeLists.txt (tests must
# be added after enable_testing()).
