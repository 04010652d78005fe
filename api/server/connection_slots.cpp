#include "api/server/connection_slots.hpp"

namespace calstand::http {

ConnectionSlots::Decision ConnectionSlots::admit(const std::string& peer) const {
  const std::string* scope = nullptr;
  if (count(peer) >= max_per_peer_)
    scope = &peer;  // that peer gives one of its own up
  else if (slots_.size() < max_total_)
    return {Verdict::admit, 0};
  const std::uint64_t victim = oldest_idle(scope);
  if (victim == 0) return {Verdict::refuse, 0};
  return {Verdict::evict, victim};
}

void ConnectionSlots::add(std::uint64_t id, const std::string& peer) {
  if (!slots_.emplace(id, Slot{peer, true, ++tick_}).second) return;
  ++per_peer_[peer];
}

void ConnectionSlots::set_idle(std::uint64_t id) {
  const auto it = slots_.find(id);
  if (it == slots_.end()) return;
  it->second.idle = true;
  it->second.idle_tick = ++tick_;
}

void ConnectionSlots::set_busy(std::uint64_t id) {
  const auto it = slots_.find(id);
  if (it != slots_.end()) it->second.idle = false;
}

void ConnectionSlots::remove(std::uint64_t id) {
  const auto it = slots_.find(id);
  if (it == slots_.end()) return;
  const auto peer = per_peer_.find(it->second.peer);
  if (peer != per_peer_.end() && --peer->second == 0) per_peer_.erase(peer);
  slots_.erase(it);
}

std::size_t ConnectionSlots::count(const std::string& peer) const {
  const auto it = per_peer_.find(peer);
  return it == per_peer_.end() ? 0 : it->second;
}

std::uint64_t ConnectionSlots::oldest_idle(const std::string* peer) const {
  std::uint64_t best_id = 0;
  std::uint64_t best_tick = 0;
  for (const auto& [id, s] : slots_) {
    if (!s.idle || (peer && s.peer != *peer)) continue;
    if (best_id == 0 || s.idle_tick < best_tick) {
      best_id = id;
      best_tick = s.idle_tick;
    }
  }
  return best_id;
}

}  // namespace calstand::http
