#include "tools/standctl/event_stream_decoder.hpp"

#include <boost/asio/buffer.hpp>
#include <cstdint>
#include <limits>

namespace calstand::standctl {

namespace bhttp = boost::beast::http;

EventStreamDecoder::EventStreamDecoder() {
  // A stream lasts as long as its session. Not boost::none: Boost 1.74 compares a
  // Content-Length against the empty optional as "over the limit" (an error reply's body).
  parser_.body_limit(std::numeric_limits<std::uint64_t>::max());
  parser_.eager(true);  // body bytes in the same put() as the header
  parser_.get().body().data = chunk_.data();
  parser_.get().body().size = chunk_.size();
}

// The parser wrote `n` bytes of body into chunk_: to the SSE parser, or the error body.
void EventStreamDecoder::take(std::size_t n, std::vector<http::SseEvent>& out) {
  if (n > 0) {
    const std::string_view bytes(chunk_.data(), n);
    if (status() == 200) {
      for (auto& e : sse_.feed(bytes)) out.push_back(std::move(e));
    } else {
      body_.append(bytes);
    }
  }
  parser_.get().body().data = chunk_.data();
  parser_.get().body().size = chunk_.size();
}

Result<std::vector<http::SseEvent>> EventStreamDecoder::feed(std::string_view bytes) {
  std::vector<http::SseEvent> out;
  unparsed_.append(bytes);
  std::size_t used = 0;
  while (used < unparsed_.size() && !parser_.is_done()) {
    boost::beast::error_code ec;
    const std::size_t n =
        parser_.put(boost::asio::buffer(unparsed_.data() + used, unparsed_.size() - used), ec);
    used += n;
    const bool body_started = parser_.is_header_done();
    if (body_started) take(chunk_.size() - parser_.get().body().size, out);
    if (ec == bhttp::error::need_buffer) continue;  // chunk_ was full; emptied by take()
    if (ec == bhttp::error::need_more) break;       // a header line still incomplete
    if (ec) return Error{"the event stream is not a valid HTTP reply: " + ec.message()};
    if (n == 0) break;
  }
  unparsed_.erase(0, used);
  return out;
}

bool EventStreamDecoder::finish() {
  if (!parser_.is_header_done()) return false;
  boost::beast::error_code ec;
  parser_.put_eof(ec);
  return !ec || parser_.is_done();
}

}  // namespace calstand::standctl
