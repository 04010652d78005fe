#pragma once
// Runs an io_context until pred() or the deadline: a generous bound for a loaded machine; the
// test fails on the assertions after it, not on time.

#include <boost/asio/io_context.hpp>
#include <chrono>

namespace calstand::drivers::testing {

template <typename Pred>
void run_until(boost::asio::io_context& io, Pred pred,
               std::chrono::seconds limit = std::chrono::seconds(10)) {
  const auto end = std::chrono::steady_clock::now() + limit;
  while (!pred() && std::chrono::steady_clock::now() < end) {
    io.run_for(std::chrono::milliseconds(20));
    io.restart();
  }
}

}  // namespace calstand::drivers::testing
