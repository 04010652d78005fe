# calstand_version: the two strings behind common/version.hpp (common/version.cpp, in
# calstand_common, builds the texts from them). Its one source file is written at
# build time by cmake/write_version.cmake (every build, so that the git describe is fresh), and
# only when its text changes: then that file recompiles and the four programs relink, nothing
# else.
set(_version_cpp ${PROJECT_BINARY_DIR}/generated/calstand_version.cpp)
add_custom_target(calstand_version_source
  COMMAND ${CMAKE_COMMAND} -DVERSION=${PROJECT_VERSION} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
          -DOUT=${_version_cpp} -P ${PROJECT_SOURCE_DIR}/cmake/write_version.cmake
  BYPRODUCTS ${_version_cpp}
  COMMENT "" VERBATIM)
add_library(calstand_version STATIC ${_version_cpp})
add_dependencies(calstand_version calstand_version_source)
target_include_directories(calstand_version PUBLIC ${PROJECT_SOURCE_DIR})
