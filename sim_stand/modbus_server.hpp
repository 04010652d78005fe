#pragma once
// The drive's Modbus server (libmodbus): Modbus TCP on a loopback port, or Modbus RTU on the
// master side of a pty, serving a RegisterBank, with the Modbus faults of [sim.faults].
//
// It never blocks the event loop for long: the loop polls the descriptors it lists and calls
// handle() for a readable one; libmodbus then reads one request (waiting at most its byte
// timeout, 0.5 s, for the rest of a request whose first bytes arrived).
// Faults, one draw per request from the modbus_faults stream: below timeout % the request is
// swallowed (no reply, the client times out); below timeout % + exception % the reply is
// exception 4 (server device failure). TCP only: after drop_connection_after_requests
// requests on one connection the server closes it (after replying), and every
// drop_connection_every_s seconds of simulated time it closes all connections.

#include <poll.h>

#include <cstdint>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "common/result.hpp"
#include "sim_stand/register_bank.hpp"
#include "sim_stand/sim_config.hpp"

struct _modbus;

namespace calstand::sim {

struct ModbusCounters {
  uint64_t requests = 0;
  uint64_t replies = 0;
  uint64_t timeouts = 0;    // swallowed by the fault
  uint64_t exceptions = 0;  // injected exception replies
  uint64_t refused = 0;     // exception replies for bad writes
  uint64_t connections = 0;
  uint64_t dropped = 0;  // connections closed by the fault
};

class ModbusServer {
 public:
  // host is where to listen (loopback in practice); port 0 picks a free one.
  static Result<std::unique_ptr<ModbusServer>> tcp(const std::string& host, int port,
                                                   RegisterBank& bank, const Faults& faults,
                                                   uint64_t seed);
  // fd: the pty master (owned by the caller); device: the slave path, for messages.
  static Result<std::unique_ptr<ModbusServer>> rtu(int fd, const std::string& device, int baud,
                                                   char parity, int unit_id, RegisterBank& bank,
                                                   const Faults& faults, uint64_t seed);
  ~ModbusServer();
  ModbusServer(const ModbusServer&) = delete;
  ModbusServer& operator=(const ModbusServer&) = delete;

  std::string endpoint() const;  // "tcp:127.0.0.1:1502" or "rtu:/dev/pts/5"
  int port() const { return port_; }

  void append_pollfds(std::vector<pollfd>& fds) const;
  // A descriptor from append_pollfds reported revents.
  void handle(const pollfd& p);
  // Periodic faults keyed on simulated time.
  void tick(double sim_time_s);

  const ModbusCounters& counters() const { return counters_; }

 private:
  ModbusServer(RegisterBank& bank, const Faults& faults, uint64_t seed);
  struct Client {
    int fd;
    uint64_t requests;
  };
  void serve(int fd, Client* client);
  void close_client(size_t i);

  _modbus* ctx_ = nullptr;
  bool tcp_ = true;
  int listen_fd_ = -1;
  int rtu_fd_ = -1;
  std::string host_, device_;
  int port_ = 0;
  std::vector<Client> clients_;
  RegisterBank& bank_;
  Faults faults_;
  std::mt19937_64 rng_;
  double next_drop_s_ = 0.0;
  ModbusCounters counters_;
};

}  // namespace calstand::sim
