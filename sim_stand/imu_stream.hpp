#pragma once
// Turns IMU samples into the bytes (or CAN frames) the configured [imu] transport carries,
// with the CAN/serial faults of [sim.faults] applied. Pure: no I/O, no clock; the caller
// writes what it returns to a pty or a socket.
//
// CAN (slcan, socketcan): the [[imu.signal]]s are grouped into frames by (id, extended) in the
// order they first appear, except that the sample_frame is always sent last (its arrival
// completes a sample). counter = sample index wrapped to the signal's raw width
// (raw = index mod 2^length, as a two's-complement pattern when signed), physical =
// raw · scale + offset. SLCAN timestamps, when on, are the sample's time in ms mod 60000.
// Serial: one encode_serial_frame per sample; counter wraps at the field's width.
// Faults, two draws per frame from the can_faults stream (always two, so the draws of
// frame n do not depend on earlier outcomes): draw 1 < loss % → the frame is not sent;
// < loss % + corrupt % → corrupted; draw 2 picks how. SLCAN corruption alternates between a
// non-hex character in the id/data and a line one character short (wrong length for its
// dlc); serial corruption flips one payload byte (its checksum then fails).

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "config/stand_config.hpp"
#include "protocol/can_frame.hpp"
#include "sim_stand/imu_model.hpp"
#include "sim_stand/sim_config.hpp"

namespace calstand::sim {

struct StreamCounters {
  uint64_t samples = 0;
  uint64_t frames = 0;     // frames (or serial frames) handed out intact
  uint64_t lost = 0;       // frames dropped by the loss fault
  uint64_t corrupted = 0;  // frames corrupted
};

class ImuStream {
 public:
  // Throws std::invalid_argument if the [imu] section cannot be emitted (no signals, no
  // serial_frame for serial, a signal that does not validate). The CAN signal map is
  // `signals` (the merged DBC + [[imu.signal]] map, config::can_signal_map), or the
  // config's [[imu.signal]] list when the overload without it is used.
  ImuStream(const config::ImuConfig& imu, const SimConfig& sim,
            std::vector<protocol::CanSignalSpec> signals);
  ImuStream(const config::ImuConfig& imu, const SimConfig& sim)
      : ImuStream(imu, sim, imu.signals) {}

  // The CAN frames of one sample, in sending order, faults not applied.
  std::vector<protocol::CanFrame> can_frames(const ImuSample& s) const;
  // The SLCAN text of one sample (faults applied): appended to out.
  void append_slcan(const ImuSample& s, std::string& out);
  // The frames of one sample for SocketCAN (loss applied; corruption does not apply).
  std::vector<protocol::CanFrame> socketcan_frames(const ImuSample& s);
  // The serial frame of one sample (faults applied): appended to out.
  void append_serial(const ImuSample& s, std::string& out);

  const StreamCounters& counters() const { return counters_; }

 private:
  struct FrameLayout {
    uint32_t id;
    bool extended;
    std::vector<size_t> signals;  // indices into signals_
  };
  double quantity_value(const ImuSample& s, protocol::Quantity q, int counter_bits,
                        bool counter_signed, double scale, double offset) const;
  enum class Fate { send, lose, corrupt };
  Fate draw_fate(uint64_t& how);

  const config::ImuConfig& imu_;
  double rate_hz_;
  bool timestamps_;
  double loss_percent_, corrupt_percent_;
  std::vector<protocol::CanSignalSpec> signals_;
  std::vector<FrameLayout> frames_;
  std::mt19937_64 fault_rng_;
  StreamCounters counters_;
};

}  // namespace calstand::sim
