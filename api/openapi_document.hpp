#pragma once
// The OpenAPI 3.1 description of standd's HTTP API as JSON text: docs/openapi.yaml, converted
// when standd is built (scripts/openapi_to_cpp.py), so the daemon serves the description of
// the routes it was built with (GET /v1/openapi.json) and the YAML stays the one source.

#include <string_view>

namespace calstand::api {

// The whole document, compact JSON (ASCII). Never empty: the build fails without it.
std::string_view openapi_json();

}  // namespace calstand::api
