#pragma once
// HttpLimits: the bounds that keep one client from holding or flooding standd. Every number
// is a cap on a resource a remote peer controls (bytes it sends, time it takes, sockets it
// opens). Defaults follow docs/api.md (bodies over 1 MiB get 413); tests shrink the timeouts.

#include <chrono>
#include <cstddef>

namespace calstand::http {

struct HttpLimits {
  std::size_t max_body_bytes = 1024 * 1024;  // docs/api.md: larger bodies get 413
  std::size_t max_header_bytes = 16 * 1024;  // request line + fields; larger get 431
  // Time a client has to deliver a request's line and header fields, counted from the moment
  // the server starts waiting for it (so it also bounds an idle keep-alive connection): a
  // client that trickles its headers a byte at a time cannot hold a slot for long.
  std::chrono::milliseconds header_timeout{5000};
  // Time a client has to deliver one whole request, headers and body, from the same moment.
  std::chrono::milliseconds request_timeout{15000};
  // Time one response write (or one SSE event write) may take before the peer is dropped.
  std::chrono::milliseconds write_timeout{15000};
  // Interval of the ": keepalive" comment on an idle event stream (keeps proxies and NATs open,
  // and finds dead peers).
  std::chrono::milliseconds sse_keepalive{15000};
  // Open connections at once, and at most this many from one peer (a uid on the Unix socket, an
  // address on TCP). A newcomer beyond either takes the slot of the oldest connection that is
  // waiting for a request (connection_slots.hpp); only when none is, it gets a canned 503.
  std::size_t max_connections = 128;
  std::size_t max_connections_per_peer = 64;
  // Event bytes queued for one slow SSE reader before it is dropped.
  std::size_t max_sse_queue_bytes = 1024 * 1024;
};

}  // namespace calstand::http
