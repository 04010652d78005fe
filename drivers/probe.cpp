#include "drivers/probe.hpp"

#include <boost/asio/io_context.hpp>
#include <chrono>
#include <exception>
#include <optional>

#include "drivers/make_drivers.hpp"

namespace calstand::drivers {

namespace {

Result<nlohmann::json> probe_table(const config::TableConfig& config) {
  std::unique_ptr<TableDriver> table;
  try {
    table = make_table_driver(config);
  } catch (const std::exception& e) {
    return Error{std::string("table: ") + e.what()};
  }
  if (auto ok = table->connect(); !ok) return Error{"table: " + ok.error().message};
  auto state = table->read_state();
  if (!state) return Error{"table: " + state.error().message};
  nlohmann::json axes = nlohmann::json::object();
  for (size_t i = 0; i < config.axes.size() && i < state->axes.size(); ++i) {
    const AxisState& a = state->axes[i];
    axes[config.axes[i].name] = {{"encoder_deg", a.encoder_deg},
                                 {"in_position", a.in_position},
                                 {"fault", a.fault},
                                 {"interlock_ok", a.interlock_ok},
                                 {"status_raw", a.status_raw}};
  }
  table->disconnect();
  return nlohmann::json{{"transport", table->describe()}, {"axes", axes}};
}

Result<nlohmann::json> probe_imu(const config::ImuConfig& config, double listen_s) {
  boost::asio::io_context io;  // outlives the source: its descriptor belongs to this context
  std::unique_ptr<ImuSource> imu;
  try {
    imu = make_imu_source(config);
  } catch (const std::exception& e) {
    return Error{std::string("IMU: ") + e.what()};
  }
  std::optional<ImuSample> last;
  std::optional<Error> failure;
  auto ok = imu->start(
      io, [&](const ImuSample& s) { last = s; },
      [&](const Error& e) {
        failure = e;
        io.stop();
      });
  if (!ok) return Error{ok.error().message};
  io.run_for(std::chrono::duration_cast<std::chrono::nanoseconds>(
      std::chrono::duration<double>(listen_s > 0 ? listen_s : 1.0)));
  const ImuStats stats = imu->stats();
  const std::string described = imu->describe();
  imu->stop();
  if (failure && !last) return Error{"IMU: " + failure->message};
  if (!last) {
    return Error{"IMU " + described + ": no sample within " + std::to_string(listen_s) +
                 " s (frames " + std::to_string(stats.frames) + ", errors " +
                 std::to_string(stats.errors) + ")"};
  }
  nlohmann::json sample = {
      {"acc", {last->acc_mps2.x(), last->acc_mps2.y(), last->acc_mps2.z()}},
      {"gyro", {last->gyro_radps.x(), last->gyro_radps.y(), last->gyro_radps.z()}}};
  if (last->temperature_c) sample["temperature"] = *last->temperature_c;
  if (last->counter) sample["counter"] = *last->counter;
  return nlohmann::json{{"transport", described},   {"rate_hz", stats.rate_hz},
                        {"frames", stats.frames},   {"errors", stats.errors},
                        {"samples", stats.samples}, {"lost", stats.lost},
                        {"listen_s", listen_s},     {"sample", sample}};
}

}  // namespace

Result<nlohmann::json> probe_stand(const config::StandConfig& config, double listen_s) {
  auto table = probe_table(config.table);
  if (!table) return table.error();
  auto imu = probe_imu(config.imu, listen_s);
  if (!imu) return imu.error();
  return nlohmann::json{{"table", *table}, {"imu", *imu}};
}

}  // namespace calstand::drivers
