# What an HTTP client of standd shares with the server: the listen-address forms and the
# server-sent-events framing. No Beast server here: standctl links this, not api/server.
calstand_library(calstand_api DEPS calstand_common nlohmann_json::nlohmann_json)
add_subdirectory(server)

# GET /v1/openapi.json: docs/openapi.yaml as JSON text, generated at build time so that the
# YAML is the one source. The generator stops the build with the file and line when the YAML
# does not parse (python3-yaml, scripts/deps demo).
set(_openapi_inc ${CMAKE_CURRENT_BINARY_DIR}/generated/api/openapi_json.inc)
add_custom_command(OUTPUT ${_openapi_inc}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_CURRENT_BINARY_DIR}/generated/api
  COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/openapi_to_cpp.py
          ${PROJECT_SOURCE_DIR}/docs/openapi.yaml ${_openapi_inc}
  DEPENDS ${PROJECT_SOURCE_DIR}/docs/openapi.yaml ${PROJECT_SOURCE_DIR}/scripts/openapi_to_cpp.py
  COMMENT "docs/openapi.yaml -> openapi_json.inc"
  VERBATIM)
target_sources(calstand_api PRIVATE ${_openapi_inc})
target_include_directories(calstand_api PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
