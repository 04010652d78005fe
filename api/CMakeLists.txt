# What an HTTP client of standd shares with the server: the listen-address forms and the
# server-sent-events framing. No Beast server here: standctl links this, not api/server.
calstand_library(calstand_api DEPS calstand_common nlohmann_json::nlohmann_json)
add_subdirectory(server)
