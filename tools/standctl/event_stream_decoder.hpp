#pragma once
// EventStreamDecoder: the reply to GET …/events, decoded from whatever bytes a socket read
// returns — the HTTP status and header first, then each Server-Sent Event the moment its blank
// line arrives (not when some buffer fills). A reply other than 200 is kept whole as `body`.
// Fed by ApiClient::stream_events; a test feeds it byte by byte.

#include <array>
#include <boost/beast/http.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "api/sse.hpp"
#include "common/result.hpp"

namespace calstand::standctl {

class EventStreamDecoder {
 public:
  EventStreamDecoder();

  // The events completed by `bytes` (empty before the header is complete); an error for a
  // reply that is not HTTP.
  Result<std::vector<http::SseEvent>> feed(std::string_view bytes);
  // The peer closed: true when the reply was complete (a stream always is: it ends at close).
  bool finish();

  bool header_done() const { return parser_.is_header_done(); }
  int status() const { return static_cast<int>(parser_.get().result_int()); }
  const boost::beast::http::response_header<>& header() const { return parser_.get().base(); }
  bool finished_reply() const { return parser_.is_done(); }  // a reply with a length, all read
  const std::string& body() const { return body_; }          // of a reply other than 200
  const std::string& last_event_id() const { return sse_.last_event_id(); }

 private:
  void take(std::size_t n, std::vector<http::SseEvent>& out);
  boost::beast::http::response_parser<boost::beast::http::buffer_body> parser_;
  std::string unparsed_;  // bytes the parser has not taken yet (a header still incomplete)
  std::array<char, 4096> chunk_{};
  http::SseParser sse_;
  std::string body_;
};

}  // namespace calstand::standctl
