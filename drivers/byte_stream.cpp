#include "drivers/byte_stream.hpp"

#include <time.h>
#include <unistd.h>

#include <array>
#include <boost/asio/posix/stream_descriptor.hpp>
#include <boost/asio/write.hpp>
#include <deque>

namespace calstand::drivers {

int64_t monotonic_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return int64_t{ts.tv_sec} * 1'000'000'000 + ts.tv_nsec;
}

struct ByteStream::Impl : std::enable_shared_from_this<ByteStream::Impl> {
  Impl(boost::asio::io_context& io, int fd, std::string n) : sd(io, fd), name(std::move(n)) {}

  void read() {
    sd.async_read_some(boost::asio::buffer(buf),
                       [self = shared_from_this()](const boost::system::error_code& ec, size_t n) {
                         self->on_read(ec, n);
                       });
  }

  void on_read(const boost::system::error_code& ec, size_t n) {
    if (closed) return;
    if (ec) {
      closed = true;  // the line is gone; report once
      if (on_error) on_error(name + ": " + (ec == boost::asio::error::eof ? "end of stream" : ec.message()));
      return;
    }
    const int64_t t_ns = monotonic_ns();
    if (on_data) on_data(std::span<const uint8_t>(buf.data(), n), t_ns);
    if (!closed) read();
  }

  void send_next() {
    if (queue.empty() || writing || closed) return;
    writing = true;
    boost::asio::async_write(sd, boost::asio::buffer(queue.front()),
                             [self = shared_from_this()](const boost::system::error_code& ec, size_t) {
                               self->writing = false;
                               if (self->closed) return;
                               if (ec) {
                                 self->closed = true;
                                 if (self->on_error) self->on_error(self->name + ": write: " + ec.message());
                                 return;
                               }
                               self->queue.pop_front();
                               self->send_next();
                             });
  }

  boost::asio::posix::stream_descriptor sd;
  std::string name;
  std::array<uint8_t, 4096> buf{};
  std::deque<std::string> queue;
  bool writing = false;
  bool closed = false;
  DataHandler on_data;
  ErrorHandler on_error;
};

ByteStream::ByteStream(boost::asio::io_context& io, int fd, std::string name)
    : impl_(std::make_shared<Impl>(io, fd, std::move(name))) {}

ByteStream::~ByteStream() { close(); }

void ByteStream::start(DataHandler on_data, ErrorHandler on_error) {
  impl_->on_data = std::move(on_data);
  impl_->on_error = std::move(on_error);
  impl_->read();
}

void ByteStream::write(std::string bytes) {
  impl_->queue.push_back(std::move(bytes));
  impl_->send_next();
}

void ByteStream::write_now(std::string_view bytes) {
  if (!impl_ || impl_->closed || !impl_->sd.is_open()) return;
  [[maybe_unused]] const ssize_t n = ::write(impl_->sd.native_handle(), bytes.data(), bytes.size());
}

void ByteStream::close() {
  if (!impl_) return;
  // The handlers stay: close() may be called from inside one of them.
  impl_->closed = true;
  boost::system::error_code ignored;
  impl_->sd.cancel(ignored);
  impl_->sd.close(ignored);
}

}  // namespace calstand::drivers
