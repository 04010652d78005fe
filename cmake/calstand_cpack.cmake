# `cpack -G DEB --config BUILD/CPackConfig.cmake`: calstand_<version>_<arch>.deb, installed
# under /usr whatever prefix the tree was configured with (the path-bearing files are written at
# install time: cmake/install_paths.cmake). docs/packaging.md has the layout and the lintian
# result.
set(CPACK_PACKAGE_NAME calstand)
set(CPACK_PACKAGE_VENDOR "calstand")
set(CPACK_PACKAGE_CONTACT "calstand maintainers <maintainers@users.noreply.calstand.example>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "IMU calibration on a rotary test stand")
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_STRIP_FILES ON)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
# The extended description only: CPack writes CPACK_PACKAGE_DESCRIPTION_SUMMARY as the synopsis
# line before it (repeating it here is lintian's description-synopsis-is-duplicated error).
set(CPACK_DEBIAN_PACKAGE_DESCRIPTION "standd drives a rotary table over Modbus and records an inertial measurement
unit over CAN or serial while it runs a calibration plan; it serves an HTTP
API and stores every session. standctl is its command-line client, standcal
solves calibrations offline and sim_stand simulates a stand and an IMU.")
# Runtime libraries by their Debian package names (dpkg-shlibdeps on the installed programs).
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_GENERATE_SHLIBS OFF)
# The dashboard draws its plots with Debian's Chart.js (served from /usr/share/javascript);
# standd and the page run without it, the plots do not.
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "libjs-chart.js")
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION ON)
set(CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA
  ${PROJECT_SOURCE_DIR}/packaging/debian/conffiles ${PROJECT_SOURCE_DIR}/packaging/debian/postinst
  ${PROJECT_SOURCE_DIR}/packaging/debian/prerm ${PROJECT_SOURCE_DIR}/packaging/debian/postrm)
include(CPack)
