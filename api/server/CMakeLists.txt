# The HTTP server (Boost.Beast): connections, authentication, routing to an ApiBackend,
# request bodies, SSE streams and the metrics text.
calstand_library(calstand_http DEPS calstand_api calstand_common Boost::boost Threads::Threads
  nlohmann_json::nlohmann_json spdlog::spdlog)
target_compile_definitions(calstand_http PUBLIC BOOST_BEAST_USE_STD_STRING_VIEW)
calstand_pch(calstand_http <utility> <boost/asio.hpp> <boost/beast/core.hpp> <boost/beast/http.hpp>
  <spdlog/spdlog.h> <nlohmann/json.hpp>)
