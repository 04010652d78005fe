add_library(calstand_common INTERFACE)
target_include_directories(calstand_common INTERFACE ${PROJECT_SOURCE_DIR})
