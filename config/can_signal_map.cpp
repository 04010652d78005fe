#include "config/can_signal_map.hpp"

#include <utility>

#include "config/read_text_file.hpp"
#include "protocol/dbc.hpp"

namespace calstand::config {

std::vector<protocol::CanSignalSpec> merge_can_signals(
    std::vector<protocol::CanSignalSpec> dbc,
    const std::vector<protocol::CanSignalSpec>& overrides) {
  for (const protocol::CanSignalSpec& s : overrides) {
    std::erase_if(dbc, [&](const protocol::CanSignalSpec& d) { return d.quantity == s.quantity; });
    dbc.push_back(s);
  }
  return dbc;
}

std::vector<protocol::CanSignalSpec> can_signal_map(const ImuConfig& imu) {
  if (imu.resolved_signals) return *imu.resolved_signals;
  std::vector<protocol::CanSignalSpec> dbc;
  if (!imu.dbc.empty())
    dbc = protocol::dbc_signals(protocol::parse_dbc(read_text_file(imu.dbc), imu.dbc), imu.dbc);
  return merge_can_signals(std::move(dbc), imu.signals);
}

}  // namespace calstand::config
