# standd (owned by the daemon issue), the HTTP layer and standctl (daemon/http, daemon/standctl).
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/http/CMakeLists.txt)
  add_subdirectory(http)
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/standctl/CMakeLists.txt)
  add_subdirectory(standctl)
endif()
