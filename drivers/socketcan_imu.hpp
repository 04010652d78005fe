#pragma once
// SocketCanImu: an IMU on a Linux CAN interface (AF_CAN raw socket), read on the Asio loop.
//
// The socket receives every frame plus error frames (CAN_RAW_ERR_FILTER = all); SO_TIMESTAMP
// gives the kernel's arrival time, moved onto CLOCK_MONOTONIC (socketcan_frame.hpp). Error
// frames count as errors; bus-off is also reported through on_error (the daemon fails the
// step: no samples will come). Frames go through the same SampleAssembler as SLCAN.
// The bitrate is the interface's (ip link set … bitrate), not set here.
// On a kernel without AF_CAN, start() fails with "SocketCAN unavailable: the kernel has no
// AF_CAN support (socket: Address family not supported)".

#include <memory>
#include <vector>

#include "config/stand_config.hpp"
#include "drivers/imu_common.hpp"
#include "drivers/imu_source.hpp"
#include "protocol/sample_assembler.hpp"

namespace calstand::drivers {

class SocketCanImu final : public ImuSource {
 public:
  SocketCanImu(config::ImuConfig config, std::vector<protocol::CanSignalSpec> signals);
  ~SocketCanImu() override;

  Result<void> start(boost::asio::io_context& io, SampleHandler on_sample,
                     ErrorHandler on_error) override;
  void stop() override;
  ImuStats stats() const override;
  std::string describe() const override { return "socketcan " + config_.interface; }

 private:
  struct Impl;
  config::ImuConfig config_;
  std::vector<protocol::CanSignalSpec> signals_;
  std::shared_ptr<Impl> impl_;
  ImuStats final_stats_;  // kept over stop()
};

}  // namespace calstand::drivers
