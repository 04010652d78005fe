calstand_library(calstand_plans DEPS calstand_calibration calstand_config PkgConfig::TOMLPP)
file(GLOB _plans CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.toml)
install(FILES ${_plans} DESTINATION ${CMAKE_INSTALL_DATADIR}/standd/plans)
