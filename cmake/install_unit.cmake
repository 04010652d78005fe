# Install-time script (included by the install(CODE) of systemd/CMakeLists.txt, which sets
# CALSTAND_UNIT_IN, CALSTAND_UNIT_STAGING and the CALSTAND_REL_* names): writes standd.service
# with the paths of this install and installs it under the prefix's lib/systemd/system.
# file(INSTALL) honours DESTDIR and records the file in install_manifest.txt.
include(${CMAKE_CURRENT_LIST_DIR}/install_paths.cmake)
set(CALSTAND_SBINDIR "${CALSTAND_INSTALL_SBINDIR}")
set(CALSTAND_DOCDIR "${CALSTAND_INSTALL_DOCDIR}")
configure_file("${CALSTAND_UNIT_IN}" "${CALSTAND_UNIT_STAGING}/standd.service" @ONLY)
file(INSTALL "${CALSTAND_UNIT_STAGING}/standd.service"
  DESTINATION "${CALSTAND_INSTALL_LIBDIR_SYSTEMD}/systemd/system"
  PERMISSIONS OWNER_READ OWNER_WRITE GROUP_READ WORLD_READ)
