#include "drivers/make_drivers.hpp"

#include <fstream>
#include <sstream>
#include <stdexcept>

#include "common/located_error.hpp"
#include "drivers/modbus_table.hpp"
#include "drivers/serial_imu.hpp"
#include "drivers/slcan_imu.hpp"
#include "drivers/socketcan_imu.hpp"
#include "protocol/dbc.hpp"

namespace calstand::drivers {

std::unique_ptr<TableDriver> make_table_driver(const config::TableConfig& config) {
  if (config.axes.empty()) throw std::invalid_argument("[table] has no [[table.axis]]");
  return std::make_unique<ModbusTable>(config);
}

std::vector<protocol::CanSignalSpec> resolve_can_signals(const config::ImuConfig& config) {
  std::vector<protocol::CanSignalSpec> out;
  if (!config.dbc.empty()) {
    std::ifstream in(config.dbc, std::ios::binary);
    if (!in) throw LocatedError(config.dbc, 0, "", "cannot read the DBC file (imu.dbc)");
    std::ostringstream text;
    text << in.rdbuf();
    out = protocol::dbc_signals(protocol::parse_dbc(text.str(), config.dbc), config.dbc);
  }
  for (const protocol::CanSignalSpec& s : config.signals) {
    std::erase_if(out, [&](const protocol::CanSignalSpec& d) { return d.quantity == s.quantity; });
    out.push_back(s);
  }
  return out;
}

std::unique_ptr<ImuSource> make_imu_source(const config::ImuConfig& config) {
  switch (config.transport) {
    case config::ImuTransport::slcan:
      return std::make_unique<SlcanImu>(config, resolve_can_signals(config));
    case config::ImuTransport::socketcan:
      return std::make_unique<SocketCanImu>(config, resolve_can_signals(config));
    case config::ImuTransport::serial:
      return std::make_unique<SerialImu>(config);
  }
  throw std::invalid_argument("unknown IMU transport");
}

}  // namespace calstand::drivers
