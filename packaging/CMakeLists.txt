# What a Debian package (and `cmake --install`) carries besides the programs: man pages,
# bash completion, the example configurations, the documents, and the copyright, changelog
# and lintian override that Debian expects. docs/packaging.md describes the layout; the CPack
# settings are in cmake/calstand_cpack.cmake.
set(_doc_dir ${CMAKE_INSTALL_DATADIR}/doc/calstand)

# Man pages from the programs' own --help and --version (help2man), where help2man is found:
# a build without it has no man pages and is otherwise complete; the package test requires them.
# Not in the sanitizer tree, which is never packaged (and whose standd nothing else needs).
find_program(CALSTAND_HELP2MAN help2man)
find_program(CALSTAND_GZIP gzip)
if(CALSTAND_HELP2MAN AND CALSTAND_GZIP AND NOT CALSTAND_SANITIZE)
  set(_man_dir ${CMAKE_CURRENT_BINARY_DIR}/man)
  file(MAKE_DIRECTORY ${_man_dir})
  set(_pages)
  foreach(_entry "standd|8|calibration stand daemon (HTTP API, sessions)"
      "standctl|1|operate standd, the IMU calibration stand daemon"
      "standcal|1|offline IMU calibration on a rotary stand"
      "sim_stand|1|simulated rotary table and IMU with a known truth")
    string(REPLACE "|" ";" _entry "${_entry}")
    list(GET _entry 0 _prog)
    list(GET _entry 1 _section)
    list(GET _entry 2 _name)
    set(_page ${_man_dir}/${_prog}.${_section})
    add_custom_command(OUTPUT ${_page}.gz
      COMMAND ${CALSTAND_HELP2MAN} --no-info --section=${_section} --name=${_name}
              --include=${CMAKE_CURRENT_SOURCE_DIR}/man.h2m --output=${_page}
              $<TARGET_FILE:${_prog}>
      COMMAND ${CALSTAND_GZIP} -9nf ${_page}
      DEPENDS ${_prog} ${CMAKE_CURRENT_SOURCE_DIR}/man.h2m
      COMMENT "man page ${_prog}(${_section})" VERBATIM)
    list(APPEND _pages ${_page}.gz)
    install(FILES ${_page}.gz DESTINATION ${CMAKE_INSTALL_MANDIR}/man${_section})
  endforeach()
  add_custom_target(calstand_man ALL DEPENDS ${_pages})
endif()

# One completion script for both CLI11 programs: it reads their --help.
foreach(_prog standctl standcal)
  install(FILES bash-completion/calstand DESTINATION ${CMAKE_INSTALL_DATADIR}/bash-completion/completions
    RENAME ${_prog})
endforeach()

# Debian's changelog, maximally compressed without a timestamp (gzip -9n), dated by
# SOURCE_DATE_EPOCH when it is set (string(TIMESTAMP) honours it). The version has no Debian
# revision (calstand_<version>_amd64.deb), which makes this a native package: its changelog is
# changelog.gz, not changelog.Debian.gz (lintian wrong-name-for-changelog-of-native-package).
if(CALSTAND_GZIP)
  set(CALSTAND_MAINTAINER "calstand maintainers <maintainers@users.noreply.calstand.example>")
  string(TIMESTAMP CALSTAND_CHANGELOG_DATE "%a, %d %b %Y %H:%M:%S +0000" UTC)
  configure_file(changelog.Debian.in ${CMAKE_CURRENT_BINARY_DIR}/changelog.Debian @ONLY)
  add_custom_command(OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/changelog.Debian.gz
    COMMAND ${CALSTAND_GZIP} -9nc ${CMAKE_CURRENT_BINARY_DIR}/changelog.Debian
            > ${CMAKE_CURRENT_BINARY_DIR}/changelog.Debian.gz
    DEPENDS ${CMAKE_CURRENT_BINARY_DIR}/changelog.Debian)
  add_custom_target(calstand_changelog ALL DEPENDS ${CMAKE_CURRENT_BINARY_DIR}/changelog.Debian.gz)
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/changelog.Debian.gz DESTINATION ${_doc_dir}
    RENAME changelog.gz)
endif()
install(FILES copyright DESTINATION ${_doc_dir})
install(FILES lintian-overrides DESTINATION ${CMAKE_INSTALL_DATADIR}/lintian/overrides
  RENAME calstand)
install(FILES ${PROJECT_SOURCE_DIR}/README.md ${PROJECT_SOURCE_DIR}/docs/operations.md
  ${PROJECT_SOURCE_DIR}/docs/configuration.md ${PROJECT_SOURCE_DIR}/docs/packaging.md
  ${PROJECT_SOURCE_DIR}/docs/api.md ${PROJECT_SOURCE_DIR}/docs/plans.md
  DESTINATION ${_doc_dir})
install(FILES ${PROJECT_SOURCE_DIR}/config/standd.example.toml ${PROJECT_SOURCE_DIR}/config/sim.toml
  DESTINATION ${_doc_dir}/examples)

# The example configurations in the install's configuration directory (/etc/standd for a
# package: conffiles, packaging/debian/conffiles), chosen at install time like the unit's
# paths. standd.toml itself is never installed: the operator writes it from the example.
install(CODE "
  set(CALSTAND_REL_SBINDIR \"${CMAKE_INSTALL_SBINDIR}\")
  set(CALSTAND_REL_DATADIR \"${CMAKE_INSTALL_DATADIR}\")
  set(CALSTAND_REL_SYSCONFDIR \"${CMAKE_INSTALL_SYSCONFDIR}\")
  include(\"${PROJECT_SOURCE_DIR}/cmake/install_paths.cmake\")
  file(INSTALL \"${PROJECT_SOURCE_DIR}/config/standd.example.toml\"
    DESTINATION \"\${CALSTAND_INSTALL_SYSCONFDIR}/standd\" RENAME standd.toml.example
    PERMISSIONS OWNER_READ OWNER_WRITE GROUP_READ WORLD_READ)
  file(INSTALL \"${PROJECT_SOURCE_DIR}/config/sim.toml\"
    DESTINATION \"\${CALSTAND_INSTALL_SYSCONFDIR}/standd\"
    PERMISSIONS OWNER_READ OWNER_WRITE GROUP_READ WORLD_READ)
")
