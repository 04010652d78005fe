# The Debian package built from this tree with cpack, and `cmake --install --prefix P`, checked
# file by file (test_package.py). They install the built tree and never build: run them after
# the build. The package case needs dpkg-deb, dpkg-shlibdeps, lintian and help2man
# (scripts/deps test). What is packaged is the release build: the sanitizer tree's binaries
# are not a product (no_sanitize; packaging them took 190 s of the sanitizer pass).
if(TARGET standd AND TARGET standctl AND TARGET standcal AND TARGET sim_stand)
  foreach(_case deb install_prefix)
    add_test(NAME package_${_case}
      COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_package.py
              --build ${PROJECT_BINARY_DIR} --source ${PROJECT_SOURCE_DIR}
              --cmake ${CMAKE_COMMAND} --cpack ${CMAKE_CPACK_COMMAND} ${_case})
    set_tests_properties(package_${_case} PROPERTIES TIMEOUT 600 LABELS "package;no_sanitize"
      RESOURCE_LOCK calstand_install SKIP_RETURN_CODE 77)
  endforeach()
endif()
