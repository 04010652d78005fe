# calstand_http: standd's HTTP/1.1 API (Boost.Beast, header-only) on the daemon's io_context.
calstand_library(calstand_http DEPS calstand_common Boost::boost Threads::Threads nlohmann_json::nlohmann_json spdlog::spdlog)
# Beast's string_view is std::string_view, so that Beast and our code share one type.
target_compile_definitions(calstand_http PUBLIC BOOST_BEAST_USE_STD_STRING_VIEW)
