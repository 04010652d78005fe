#pragma once
// ConnectionSlots: who holds the API's connection slots, and who gives one up when a new
// connection needs it. Without this, one client holding every slot (idle, or reconnecting
// slowly) locks every other client out; with it:
//   - a connection that is waiting for a request (it has not sent a complete one: idle since
//     accept or since its last reply, or sending its headers slowly) can be evicted; one whose
//     request is being answered, or that follows an event stream, cannot;
//   - a new connection from a peer that holds max_per_peer slots takes the slot of that
//     peer's oldest idle connection (a second client on the same host must get in: evict, do
//     not refuse); otherwise, with every slot taken, the oldest idle connection of anyone;
//   - only when no connection that could give its slot up exists is the newcomer refused.
// A peer is a uid on the Unix socket (SO_PEERCRED) and an address on TCP. "Oldest" is by the
// moment the connection became idle, counted in ticks of this object: no clock, so the
// policy is tested exactly. Pure bookkeeping: closing the evicted socket is the caller's job.

#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <unordered_map>

namespace calstand::http {

class ConnectionSlots {
 public:
  ConnectionSlots(std::size_t max_total, std::size_t max_per_peer)
      : max_total_(max_total), max_per_peer_(max_per_peer) {}

  enum class Verdict { admit, evict, refuse };
  struct Decision {
    Verdict verdict = Verdict::admit;
    std::uint64_t evict_id = 0;  // for Verdict::evict: the connection to close first
  };

  // What to do with a new connection from `peer` (nothing changes until add/remove).
  Decision admit(const std::string& peer) const;

  // A new connection holds a slot; it starts idle (it has sent nothing yet).
  void add(std::uint64_t id, const std::string& peer);
  // Waiting for (the rest of) a request: may be evicted, oldest first.
  void set_idle(std::uint64_t id);
  // A complete request arrived (answering it, or streaming events): keeps its slot.
  void set_busy(std::uint64_t id);
  void remove(std::uint64_t id);  // idempotent

  std::size_t size() const { return slots_.size(); }
  std::size_t count(const std::string& peer) const;

 private:
  struct Slot {
    std::string peer;
    bool idle = true;
    std::uint64_t idle_tick = 0;  // when it became idle
  };
  // The oldest idle connection (of `peer`, or of anyone when peer is null); 0 when none.
  std::uint64_t oldest_idle(const std::string* peer) const;

  std::size_t max_total_;
  std::size_t max_per_peer_;
  std::uint64_t tick_ = 0;
  std::unordered_map<std::uint64_t, Slot> slots_;
  std::map<std::string, std::size_t> per_peer_;
};

}  // namespace calstand::http
