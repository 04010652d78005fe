#include "api/openapi_document.hpp"

namespace calstand::api {

std::string_view openapi_json() {
  static constexpr std::string_view text =
#include "api/openapi_json.inc"
      ;
  return text;
}

}  // namespace calstand::api
