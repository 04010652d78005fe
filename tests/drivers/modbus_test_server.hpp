#pragma once
// A real Modbus server for driver tests: libmodbus on TCP loopback or on an RTU serial line,
// in its own thread, with a register mapping the test inspects and a hook that plays the
// drive (reacts to commands). Faults: stay silent for the next N requests (timeouts), answer
// an exception for requests touching one address, drop the connection after the next request.

#include <modbus/modbus.h>
#include <netinet/in.h>
#include <sys/select.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <functional>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <utility>
#include <vector>

namespace calstand::drivers::testing {

class ModbusTestServer {
 public:
  using Hook = std::function<void(modbus_mapping_t*)>;

  // TCP on 127.0.0.1, a free port.
  static std::unique_ptr<ModbusTestServer> tcp(Hook hook) {
    auto s = std::unique_ptr<ModbusTestServer>(new ModbusTestServer(std::move(hook)));
    s->ctx_ = modbus_new_tcp("127.0.0.1", 0);
    s->listen_fd_ = modbus_tcp_listen(s->ctx_, 1);
    if (s->listen_fd_ < 0) throw std::runtime_error("modbus_tcp_listen failed");
    sockaddr_in addr{};
    socklen_t len = sizeof addr;
    getsockname(s->listen_fd_, reinterpret_cast<sockaddr*>(&addr), &len);
    s->port_ = ntohs(addr.sin_port);
    s->thread_ = std::thread([p = s.get()] { p->run_tcp(); });
    return s;
  }

  // RTU on a serial device path (one end of a pty pair).
  static std::unique_ptr<ModbusTestServer> rtu(const std::string& device, int unit, Hook hook) {
    auto s = std::unique_ptr<ModbusTestServer>(new ModbusTestServer(std::move(hook)));
    s->ctx_ = modbus_new_rtu(device.c_str(), 115200, 'N', 8, 1);
    modbus_set_slave(s->ctx_, unit);
    if (!s->ctx_ || modbus_connect(s->ctx_) != 0)
      throw std::runtime_error("rtu server: connect failed");
    s->thread_ = std::thread([p = s.get()] { p->run_rtu(); });
    return s;
  }

  ~ModbusTestServer() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
    if (listen_fd_ >= 0) ::close(listen_fd_);
    modbus_close(ctx_);
    modbus_free(ctx_);
    modbus_mapping_free(map_);
  }

  int port() const { return port_; }

  // Registers, under the server's lock.
  template <typename F>
  void with_map(F&& f) {
    std::lock_guard<std::mutex> lock(mutex_);
    f(map_);
  }

  std::atomic<int> silent_requests{0};     // do not answer the next N requests …
  std::atomic<int> silent_address{-1};     // … (if ≥ 0: the next N that start at this address)
  std::atomic<int> exception_address{-1};  // answer ILLEGAL DATA ADDRESS when touched
  std::atomic<bool> drop_after_next{false};
  std::atomic<int> requests{0};
  std::atomic<int> connections{0};

  // Every request as (function code, first address), in arrival order: answered or not.
  std::vector<std::pair<int, int>> request_log() {
    std::lock_guard<std::mutex> lock(mutex_);
    return log_;
  }

 private:
  explicit ModbusTestServer(Hook hook)
      : hook_(std::move(hook)), map_(modbus_mapping_new(64, 64, 1000, 1000)) {}

  bool readable(int fd) const {
    fd_set set;
    FD_ZERO(&set);
    FD_SET(fd, &set);
    timeval tv{0, 20000};
    return select(fd + 1, &set, nullptr, nullptr, &tv) > 0;
  }

  // One request; false when the peer went away.
  bool serve_one() {
    uint8_t req[MODBUS_TCP_MAX_ADU_LENGTH];
    const int n = modbus_receive(ctx_, req);
    if (n < 0) return false;
    if (n == 0) return true;  // not for us
    ++requests;
    const int hl = modbus_get_header_length(ctx_);
    const int addr = (req[hl + 1] << 8) | req[hl + 2];
    {
      std::lock_guard<std::mutex> lock(mutex_);
      log_.emplace_back(req[hl], addr);
    }
    if (silent_requests > 0 && (silent_address < 0 || silent_address == addr)) {
      --silent_requests;
      return true;
    }
    const int count = (req[hl] == 0x06 || req[hl] == 0x05) ? 1 : ((req[hl + 3] << 8) | req[hl + 4]);
    const int ex = exception_address;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (ex >= 0 && ex >= addr && ex < addr + count) {
        modbus_reply_exception(ctx_, req, MODBUS_EXCEPTION_ILLEGAL_DATA_ADDRESS);
      } else {
        modbus_reply(ctx_, req, n, map_);
        if (hook_) hook_(map_);
      }
    }
    if (drop_after_next.exchange(false)) return false;
    return true;
  }

  void run_tcp() {
    while (!stop_) {
      if (!readable(listen_fd_)) continue;
      int fd = listen_fd_;
      const int client = modbus_tcp_accept(ctx_, &fd);
      if (client < 0) continue;
      ++connections;
      while (!stop_) {
        if (!readable(client)) continue;
        if (!serve_one()) break;
      }
      ::close(client);
    }
  }

  void run_rtu() {
    const int fd = modbus_get_socket(ctx_);
    while (!stop_) {
      if (!readable(fd)) continue;
      serve_one();
    }
  }

  Hook hook_;
  modbus_t* ctx_ = nullptr;
  modbus_mapping_t* map_;
  int listen_fd_ = -1;
  int port_ = 0;
  std::mutex mutex_;
  std::vector<std::pair<int, int>> log_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace calstand::drivers::testing
