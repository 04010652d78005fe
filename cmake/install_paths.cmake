# Included at install time (from install(CODE) of systemd/ and packaging/): the directories
# of this install, from CMAKE_INSTALL_PREFIX as it is *now* — `cmake --install --prefix P`
# and CPack (which installs under /usr into its staging DESTDIR) both set it — rather than the
# prefix the build tree was configured with. CALSTAND_REL_* are the configure-time
# GNUInstallDirs relative names (absolute ones are taken as they are).
#
# Gives CALSTAND_INSTALL_SBINDIR, _DOCDIR, _SYSCONFDIR, _LIBDIR_SYSTEMD (the prefix's lib/, where
# systemd, sysusers and tmpfiles look for packaged files: /usr/lib for a package).
set(_prefix "${CMAKE_INSTALL_PREFIX}")
string(REGEX REPLACE "/+$" "" _prefix "${_prefix}")
function(_calstand_under out rel)
  if(IS_ABSOLUTE "${rel}")
    set(${out} "${rel}" PARENT_SCOPE)
  else()
    set(${out} "${_prefix}/${rel}" PARENT_SCOPE)
  endif()
endfunction()
_calstand_under(CALSTAND_INSTALL_SBINDIR "${CALSTAND_REL_SBINDIR}")
_calstand_under(CALSTAND_INSTALL_DOCDIR "${CALSTAND_REL_DATADIR}/doc/calstand")
_calstand_under(CALSTAND_INSTALL_LIBDIR_SYSTEMD "lib")
# GNUInstallDirs' rule, applied to the install-time prefix: /usr keeps its configuration in /etc.
if(_prefix STREQUAL "/usr" OR _prefix STREQUAL "")
  set(CALSTAND_INSTALL_SYSCONFDIR "/etc")
else()
  _calstand_under(CALSTAND_INSTALL_SYSCONFDIR "${CALSTAND_REL_SYSCONFDIR}")
endif()
