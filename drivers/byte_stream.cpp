#include "drivers/byte_stream.hpp"

#include <fcntl.h>
#include <time.h>
#include <unistd.h>

#include <array>
#include <boost/asio/posix/stream_descriptor.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/asio/write.hpp>
#include <cerrno>
#include <cstring>
#include <deque>
#include <optional>

namespace calstand::drivers {

std::chrono::nanoseconds read_interval(double read_interval_ms) {
  return std::chrono::nanoseconds(static_cast<int64_t>(read_interval_ms * 1e6));
}

// Two ways to read, one behaviour for the user of the stream:
// - event mode (no interval): the fd sits in Asio's reactor and every burst of bytes is read
//   as it arrives;
// - polled mode (an interval): the fd is NOT in the reactor — an fd registered with epoll wakes
//   the loop on every burst even while no read is pending — and a timer drains it with
//   non-blocking reads once per interval. Writes are then plain non-blocking writes, retried
//   on the next tick when the line is full.
struct ByteStream::Impl : std::enable_shared_from_this<ByteStream::Impl> {
  Impl(boost::asio::io_context& io, int fd_in, std::string n, std::chrono::nanoseconds interval)
      : fd(fd_in), name(std::move(n)), read_interval(interval), pace(io) {
    if (polled()) {
      ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) | O_NONBLOCK);
    } else {
      sd.emplace(io, fd);
    }
  }

  bool polled() const { return read_interval.count() > 0; }

  void start_reading() {
    if (polled()) {
      schedule_poll();
    } else {
      read();
    }
  }

  void read() {
    sd->async_read_some(boost::asio::buffer(buf),
                        [self = shared_from_this()](const boost::system::error_code& ec, size_t n) {
                          self->on_read(ec, n);
                        });
  }

  void on_read(const boost::system::error_code& ec, size_t n) {
    if (closed) return;
    if (ec) {
      fail(ec == boost::asio::error::eof ? "end of stream" : ec.message());
      return;
    }
    if (on_data) on_data(std::span<const uint8_t>(buf.data(), n), monotonic_ns());
    if (!closed) read();
  }

  void schedule_poll() {
    pace.expires_after(read_interval);
    pace.async_wait([self = shared_from_this()](const boost::system::error_code& ec) {
      if (!ec && !self->closed) self->poll();
    });
  }

  void poll() {
    flush_queue();
    while (!closed) {
      const ssize_t n = ::read(fd, buf.data(), buf.size());
      if (n > 0) {
        if (on_data)
          on_data(std::span<const uint8_t>(buf.data(), static_cast<size_t>(n)), monotonic_ns());
        if (static_cast<size_t>(n) < buf.size()) break;  // drained
        continue;
      }
      if (n == 0) return fail("end of stream");
      if (errno == EAGAIN || errno == EWOULDBLOCK) break;
      if (errno == EINTR) continue;
      return fail(std::strerror(errno));
    }
    if (!closed) schedule_poll();
  }

  void fail(const std::string& why) {
    closed = true;  // the line is gone; report once
    if (on_error) on_error(name + ": " + why);
  }

  void send_next() {
    if (polled()) return flush_queue();
    if (queue.empty() || writing || closed) return;
    writing = true;
    boost::asio::async_write(
        *sd, boost::asio::buffer(queue.front()),
        [self = shared_from_this()](const boost::system::error_code& ec, size_t) {
          self->writing = false;
          if (self->closed) return;
          if (ec) return self->fail("write: " + ec.message());
          self->queue.pop_front();
          self->send_next();
        });
  }

  void flush_queue() {
    while (!queue.empty() && !closed) {
      std::string& front = queue.front();
      const ssize_t n = ::write(fd, front.data(), front.size());
      if (n < 0) {
        if (errno == EINTR) continue;
        if (errno == EAGAIN || errno == EWOULDBLOCK) return;  // the next tick tries again
        return fail(std::string("write: ") + std::strerror(errno));
      }
      front.erase(0, static_cast<size_t>(n));
      if (front.empty()) queue.pop_front();
    }
  }

  void close() {
    closed = true;
    pace.cancel();
    if (sd) {
      boost::system::error_code ignored;
      sd->cancel(ignored);
      sd->close(ignored);
    } else if (fd >= 0) {
      ::close(fd);
    }
    fd = -1;
  }

  int fd;
  std::string name;
  std::chrono::nanoseconds read_interval;
  boost::asio::steady_timer pace;
  std::optional<boost::asio::posix::stream_descriptor> sd;  // event mode only
  std::array<uint8_t, 4096> buf{};
  std::deque<std::string> queue;
  bool writing = false;
  bool closed = false;
  DataHandler on_data;
  ErrorHandler on_error;
};

ByteStream::ByteStream(boost::asio::io_context& io, int fd, std::string name,
                       std::chrono::nanoseconds read_interval)
    : impl_(std::make_shared<Impl>(io, fd, std::move(name), read_interval)) {}

ByteStream::~ByteStream() { close(); }

void ByteStream::start(DataHandler on_data, ErrorHandler on_error) {
  impl_->on_data = std::move(on_data);
  impl_->on_error = std::move(on_error);
  impl_->start_reading();
}

void ByteStream::write(std::string bytes) {
  impl_->queue.push_back(std::move(bytes));
  impl_->send_next();
}

void ByteStream::write_now(std::string_view bytes) {
  if (!impl_ || impl_->closed || impl_->fd < 0) return;
  [[maybe_unused]] const ssize_t n = ::write(impl_->fd, bytes.data(), bytes.size());
}

void ByteStream::close() {
  // The handlers stay: close() may be called from inside one of them.
  if (impl_ && impl_->fd >= 0) impl_->close();
}

}  // namespace calstand::drivers
