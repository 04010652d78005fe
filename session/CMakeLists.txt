# The session domain: a plan admitted for a stand as a step program, its travel, the live
# estimate, the result and the session's states. No threads, no sockets, no database.
calstand_library(calstand_session DEPS calstand_common calstand_planning calstand_config
  calstand_calibration calstand_noise calstand_formats nlohmann_json::nlohmann_json)
