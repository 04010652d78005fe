# The shipped calibration plans: data only (their model is planning/).
file(GLOB _plans CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.toml)
install(FILES ${_plans} DESTINATION ${CMAKE_INSTALL_DATADIR}/standd/plans)
