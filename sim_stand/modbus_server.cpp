#include "sim_stand/modbus_server.hpp"

#include <arpa/inet.h>
#include <modbus/modbus.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "sim_stand/random_streams.hpp"

namespace calstand::sim {
namespace {

uint16_t be16(const uint8_t* p) { return static_cast<uint16_t>((p[0] << 8) | p[1]); }

// The holding registers a write request changes: {address, values}. Empty for reads.
struct WriteRequest {
  bool is_write = false;
  uint16_t address = 0;
  std::vector<uint16_t> values;
};

WriteRequest parse_write(const uint8_t* q, int length, int header) {
  WriteRequest w;
  const uint8_t* pdu = q + header;
  const int n = length - header;
  if (n < 1) return w;
  switch (pdu[0]) {
    case 0x06:  // write single register: addr, value
      if (n < 5) return w;
      w = {true, be16(pdu + 1), {be16(pdu + 3)}};
      break;
    case 0x10: {  // write multiple: addr, count, bytes, values
      if (n < 6) return w;
      const int count = be16(pdu + 3);
      if (n < 6 + 2 * count) return w;
      w.is_write = true;
      w.address = be16(pdu + 1);
      for (int k = 0; k < count; ++k) w.values.push_back(be16(pdu + 6 + 2 * k));
      break;
    }
    case 0x17: {  // read/write multiple: raddr, rcount, waddr, wcount, bytes, values
      if (n < 10) return w;
      const int count = be16(pdu + 7);
      if (n < 10 + 2 * count) return w;
      w.is_write = true;
      w.address = be16(pdu + 5);
      for (int k = 0; k < count; ++k) w.values.push_back(be16(pdu + 10 + 2 * k));
      break;
    }
    default:
      break;
  }
  return w;
}

}  // namespace

ModbusServer::ModbusServer(RegisterBank& bank, const Faults& faults, uint64_t seed)
    : bank_(bank), faults_(faults), rng_(make_stream(seed, StreamId::modbus_faults)) {}

ModbusServer::~ModbusServer() {
  for (const Client& c : clients_) ::close(c.fd);
  if (listen_fd_ >= 0) ::close(listen_fd_);
  // The RTU descriptor belongs to the Pty; modbus_free does not close it.
  if (ctx_) modbus_free(ctx_);
}

Result<std::unique_ptr<ModbusServer>> ModbusServer::tcp(const std::string& host, int port,
                                                        RegisterBank& bank, const Faults& faults,
                                                        uint64_t seed) {
  std::unique_ptr<ModbusServer> s(new ModbusServer(bank, faults, seed));
  s->tcp_ = true;
  s->host_ = host;
  s->ctx_ = modbus_new_tcp(host.c_str(), port);
  if (!s->ctx_) return Error{"modbus_new_tcp: " + std::string(modbus_strerror(errno))};
  s->listen_fd_ = modbus_tcp_listen(s->ctx_, 8);
  if (s->listen_fd_ < 0) {
    return Error{"listen on " + host + ":" + std::to_string(port) + ": " + modbus_strerror(errno)};
  }
  sockaddr_in addr{};
  socklen_t len = sizeof addr;
  if (::getsockname(s->listen_fd_, reinterpret_cast<sockaddr*>(&addr), &len) != 0) {
    return Error{std::string("getsockname: ") + std::strerror(errno)};
  }
  s->port_ = ntohs(addr.sin_port);
  s->next_drop_s_ = faults.drop_connection_every_s;
  return s;
}

Result<std::unique_ptr<ModbusServer>> ModbusServer::rtu(int fd, const std::string& device, int baud,
                                                        char parity, int unit_id,
                                                        RegisterBank& bank, const Faults& faults,
                                                        uint64_t seed) {
  std::unique_ptr<ModbusServer> s(new ModbusServer(bank, faults, seed));
  s->tcp_ = false;
  s->device_ = device;
  s->rtu_fd_ = fd;
  // The path is only remembered by libmodbus: we never modbus_connect(), the pty master is
  // handed over as the context's descriptor instead.
  s->ctx_ = modbus_new_rtu(device.c_str(), baud, parity, 8, 1);
  if (!s->ctx_) return Error{"modbus_new_rtu: " + std::string(modbus_strerror(errno))};
  if (modbus_set_slave(s->ctx_, unit_id) != 0) {
    return Error{"unit_id " + std::to_string(unit_id) + ": " + modbus_strerror(errno)};
  }
  modbus_set_socket(s->ctx_, fd);
  return s;
}

std::string ModbusServer::endpoint() const {
  if (tcp_) return "tcp:" + host_ + ":" + std::to_string(port_);
  return "rtu:" + device_;
}

void ModbusServer::append_pollfds(std::vector<pollfd>& fds) const {
  if (tcp_) {
    fds.push_back({listen_fd_, POLLIN, 0});
    for (const Client& c : clients_) fds.push_back({c.fd, POLLIN, 0});
  } else {
    fds.push_back({rtu_fd_, POLLIN, 0});
  }
}

void ModbusServer::close_client(size_t i) {
  ::close(clients_[i].fd);
  clients_.erase(clients_.begin() + static_cast<long>(i));
}

void ModbusServer::handle(const pollfd& p) {
  if (!tcp_) {
    if (p.fd == rtu_fd_ && (p.revents & POLLIN)) serve(rtu_fd_, nullptr);
    return;
  }
  if (p.fd == listen_fd_) {
    if (p.revents & POLLIN) {
      const int fd = ::accept4(listen_fd_, nullptr, nullptr, SOCK_CLOEXEC);
      if (fd >= 0) {
        clients_.push_back({fd, 0});
        ++counters_.connections;
      }
    }
    return;
  }
  for (size_t i = 0; i < clients_.size(); ++i) {
    if (clients_[i].fd != p.fd) continue;
    if (p.revents & (POLLIN | POLLHUP | POLLERR)) {
      serve(p.fd, &clients_[i]);
      // serve() may have closed it (peer gone or the drop fault): find it again by fd.
    }
    return;
  }
}

void ModbusServer::serve(int fd, Client* client) {
  uint8_t query[MODBUS_TCP_MAX_ADU_LENGTH];
  modbus_set_socket(ctx_, fd);
  const int rc = modbus_receive(ctx_, query);
  auto index_of = [&]() -> long {
    for (size_t i = 0; i < clients_.size(); ++i)
      if (clients_[i].fd == fd) return static_cast<long>(i);
    return -1;
  };
  if (rc < 0) {
    // TCP: peer closed or sent garbage → drop it. RTU: a bad CRC or a stray byte; keep going.
    if (tcp_) {
      const long i = index_of();
      if (i >= 0) close_client(static_cast<size_t>(i));
    }
    return;
  }
  if (rc == 0) return;  // RTU request for another unit: not ours
  ++counters_.requests;
  const double r = percent_draw(rng_);
  if (r < faults_.modbus_timeout_percent) {
    ++counters_.timeouts;
    return;
  }
  if (r < faults_.modbus_timeout_percent + faults_.modbus_exception_percent) {
    ++counters_.exceptions;
    modbus_reply_exception(ctx_, query, MODBUS_EXCEPTION_SLAVE_OR_SERVER_FAILURE);
  } else {
    const WriteRequest w = parse_write(query, rc, modbus_get_header_length(ctx_));
    const int refuse = w.is_write ? bank_.check_write(w.address, w.values) : 0;
    if (refuse != 0) {
      ++counters_.refused;
      modbus_reply_exception(ctx_, query, static_cast<unsigned>(refuse));
    } else {
      bank_.refresh();
      modbus_mapping_t map{};
      map.nb_registers = static_cast<int>(bank_.holding().size());
      map.tab_registers = bank_.holding().data();
      map.nb_input_registers = static_cast<int>(bank_.input().size());
      map.tab_input_registers = bank_.input().data();
      if (modbus_reply(ctx_, query, rc, &map) >= 0) ++counters_.replies;
      if (w.is_write && w.address + w.values.size() <= bank_.holding().size())
        bank_.apply_write(w.address, static_cast<uint16_t>(w.values.size()));
    }
  }
  if (client && faults_.drop_connection_after_requests > 0) {
    const long i = index_of();
    if (i >= 0 && ++clients_[static_cast<size_t>(i)].requests >=
                      static_cast<uint64_t>(faults_.drop_connection_after_requests)) {
      ++counters_.dropped;
      close_client(static_cast<size_t>(i));
    }
  }
}

void ModbusServer::tick(double sim_time_s) {
  if (!tcp_ || faults_.drop_connection_every_s <= 0 || sim_time_s < next_drop_s_) return;
  next_drop_s_ += faults_.drop_connection_every_s;
  while (!clients_.empty()) {
    ++counters_.dropped;
    close_client(clients_.size() - 1);
  }
}

}  // namespace calstand::sim
