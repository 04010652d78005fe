#include "protocol/sample_assembler.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "protocol/can_signal.hpp"

namespace calstand::protocol {

SampleAssembler::SampleAssembler(const std::vector<CanSignalSpec>& signals,
                                 uint32_t sample_frame_id)
    : sample_frame_id_(sample_frame_id) {
  for (const CanSignalSpec& s : signals) {
    const std::string name(to_string(s.quantity));
    if (auto ok = validate_signal(s); !ok) {
      throw std::invalid_argument("signal " + name + ": " + ok.error().message);
    }
    const auto q = static_cast<size_t>(s.quantity);
    if (q >= kQuantityCount) throw std::invalid_argument("signal with an unknown quantity");
    if (configured_[q]) throw std::invalid_argument("quantity " + name + " has two signals");
    configured_.set(q);
    auto it = std::find_if(frames_.begin(), frames_.end(), [&](const FrameSignals& f) {
      return f.id == s.frame_id && f.extended == s.extended;
    });
    if (it == frames_.end()) {
      frames_.push_back({s.frame_id, s.extended, {}, 0});
      it = frames_.end() - 1;
    }
    it->signals.push_back(s);
    it->bytes_needed = std::max(it->bytes_needed, signal_bytes_needed(s));
    if (s.quantity == Quantity::counter) {
      counter_ = CounterTracker(s.length);
    }
  }
}

std::optional<AssembledSample> SampleAssembler::on_frame(const CanFrame& frame) {
  bool used = false;
  for (const FrameSignals& fs : frames_) {
    if (fs.id != frame.id || fs.extended != frame.extended) continue;
    if (frame.dlc < fs.bytes_needed || frame.rtr) {
      ++counters_.short_frames;
      break;
    }
    for (const CanSignalSpec& s : fs.signals) {
      const auto q = static_cast<size_t>(s.quantity);
      pending_.values[q] = extract_signal(frame, s);
      pending_.present.set(q);
      if (s.quantity == Quantity::counter) pending_.counter = extract_raw(frame, s);
    }
    used = true;
    break;
  }
  if (used) ++counters_.frames_used;

  if (frame.id != sample_frame_id_) {
    if (!used) ++counters_.frames_ignored;
    return std::nullopt;
  }
  AssembledSample done = pending_;
  pending_ = AssembledSample{};
  if ((done.present & configured_) != configured_) {
    ++counters_.incomplete;
    // The counter, if it came, still tells how many samples went by.
  }
  if (done.counter) {
    counter_.observe(*done.counter);
    counters_.lost = counter_.lost();
    counters_.duplicates = counter_.duplicates();
  }
  if ((done.present & configured_) != configured_) return std::nullopt;
  ++counters_.samples;
  return done;
}

}  // namespace calstand::protocol
