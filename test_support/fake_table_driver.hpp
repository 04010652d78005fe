#pragma once
// FakeTableDriver: a TableDriver over a FakeStand, chosen by the tests (not by #ifdef), with
// fault injection to drive every error path of the daemon (as ros2_control's test dummy):
// a call that fails on the Nth read, a fault that latches at the Nth read (cleared by
// reset_axis only, like a real drive's), a link that drops for good, an interlock that reads
// open, heartbeat writes that stop reaching the drive (its watchdog then trips). An encoder
// with modulo_deg reads the angle wrapped and is unwrapped with the real EncoderUnwrap, and
// its targets go out wrapped and are resolved by the drive. Counters let a test check that the
// table was commanded to stop and the heartbeat was kept alive. Same contract as every
// TableDriver (service_heartbeat from a second thread included); the counters are atomics so
// a test may read them from its own thread.

#include <atomic>
#include <memory>
#include <mutex>
#include <optional>
#include <vector>

#include "config/stand_config.hpp"
#include "drivers/encoder_unwrap.hpp"
#include "drivers/table_driver.hpp"
#include "test_support/fake_stand.hpp"

namespace calstand::drivers {

struct FakeTableFaults {
  std::optional<uint64_t> fail_read_at;  // the Nth read_state (1-based) returns an error once
  std::optional<uint64_t> fault_bit_at;  // from the Nth read_state on, axis 0 reads fault
  std::optional<uint64_t> link_lost_at;  // from the Nth read_state on, every call fails
  bool interlock_open = false;           // axis 0's interlock bit reads 0
  bool fail_connect = false;
  std::optional<uint64_t> heartbeat_lost_at;  // from the Nth heartbeat on, none reaches the drive
};

class FakeTableDriver final : public TableDriver {
 public:
  FakeTableDriver(const config::TableConfig& config, std::shared_ptr<FakeStand> stand,
                  FakeTableFaults faults = {});

  Result<void> connect() override;
  void disconnect() override;
  bool connected() const override { return connected_; }
  Result<TableState> read_state() override;
  Result<void> move_to(int axis, double angle_deg) override;
  Result<void> start_rate(int axis, double rate_dps) override;
  Result<void> stop_all() override;
  Result<void> reset_axis(int axis) override;
  Result<void> service_heartbeat(int64_t now_ns) override;
  int64_t last_heartbeat_ok_ns() const override { return last_heartbeat_ok_ns_; }
  std::string describe() const override { return "fake table"; }
  uint64_t error_count() const override { return errors_; }

  // For tests (any thread).
  uint64_t reads() const { return reads_; }
  uint64_t stops() const { return stops_; }
  uint64_t moves() const { return moves_; }
  uint64_t heartbeats() const { return heartbeats_; }
  uint64_t resets() const { return resets_; }
  void set_interlock_open(bool open) { interlock_open_ = open; }
  void set_heartbeat_lost(bool lost) { heartbeat_lost_ = lost; }
  // The stand loses power for `off_ms`: every call fails meanwhile (connect included); the
  // first call after it finds the drives power-cycled (FakeStand::power_cycle).
  void power_off_for(int64_t off_ms);

 private:
  Result<void> link_check();

  config::TableConfig config_;
  std::shared_ptr<FakeStand> stand_;
  FakeTableFaults faults_;
  std::atomic<bool> connected_{false};
  std::atomic<bool> link_lost_{false};
  std::mutex heartbeat_mutex_;
  int64_t last_heartbeat_ns_ = 0;
  std::atomic<int64_t> last_heartbeat_ok_ns_{0};
  std::atomic<bool> interlock_open_;
  std::atomic<bool> heartbeat_lost_{false};
  std::atomic<int64_t> off_until_ns_{0};
  std::atomic<bool> power_cycled_{true};
  std::vector<std::optional<EncoderUnwrap>> unwrap_;
  std::atomic<uint64_t> reads_{0}, stops_{0}, moves_{0}, heartbeats_{0}, errors_{0}, resets_{0};
};

}  // namespace calstand::drivers
