# calstand_common: the error types every layer shares and the small kit of things every layer
# needs once: whole-file reads, durable (atomic, fsync'ed) writes, the monotonic clock, the
# number form of error messages, CSV line splitting, the token file reader and terminal-safe
# text. No third-party dependencies, so that standcal, standctl and sim_stand link it freely.
calstand_library(calstand_common)
include(${PROJECT_SOURCE_DIR}/cmake/calstand_version.cmake)
target_link_libraries(calstand_common PUBLIC calstand_version)
