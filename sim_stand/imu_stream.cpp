#include "sim_stand/imu_stream.hpp"

#include <cmath>
#include <stdexcept>

#include "protocol/can_signal.hpp"
#include "protocol/serial_frame.hpp"
#include "protocol/slcan.hpp"
#include "sim_stand/random_streams.hpp"

namespace calstand::sim {
namespace {

using protocol::Quantity;

// The raw counter pattern for sample `index` in a field of `bits` bits, as a number.
double wrapped_counter(uint64_t index, int bits, bool is_signed) {
  if (bits >= 53) return static_cast<double>(index);  // float32 or wide: no wrap in practice
  const uint64_t mask = (uint64_t{1} << bits) - 1;
  const uint64_t raw = index & mask;
  if (is_signed && (raw >> (bits - 1)) != 0) {
    return static_cast<double>(static_cast<int64_t>(raw) - static_cast<int64_t>(mask) - 1);
  }
  return static_cast<double>(raw);
}

int field_bits(protocol::FieldType t, bool& is_signed) {
  using protocol::FieldType;
  is_signed = t == FieldType::int8 || t == FieldType::int16 || t == FieldType::int32;
  switch (t) {
    case FieldType::int8:
    case FieldType::uint8:
      return 8;
    case FieldType::int16:
    case FieldType::uint16:
      return 16;
    case FieldType::int32:
    case FieldType::uint32:
      return 32;
    case FieldType::float32:
      return 24;  // exact integers in binary32 up to 2^24
  }
  return 16;
}

char corrupt_hex_char(char c) { return c == 'G' ? 'Z' : 'G'; }

}  // namespace

ImuStream::ImuStream(const config::ImuConfig& imu, const SimConfig& sim,
                     std::vector<protocol::CanSignalSpec> signals)
    : imu_(imu),
      rate_hz_(sim.imu_rate_hz),
      timestamps_(sim.slcan_timestamps),
      loss_percent_(sim.faults.can_loss_percent),
      corrupt_percent_(sim.faults.can_corrupt_percent),
      signals_(std::move(signals)),
      fault_rng_(make_stream(sim.seed, StreamId::can_faults)) {
  if (imu.transport == config::ImuTransport::serial) {
    if (!imu.serial_frame) throw std::invalid_argument("imu.serial_frame: required for serial");
    Result<void> ok = protocol::validate_serial_frame_spec(*imu.serial_frame);
    if (!ok) throw std::invalid_argument("imu.serial_frame: " + ok.error().message);
    return;
  }
  if (signals_.empty()) throw std::invalid_argument("imu.signal: no signals to emit");
  for (size_t k = 0; k < signals_.size(); ++k) {
    const protocol::CanSignalSpec& sig = signals_[k];
    Result<void> ok = protocol::validate_signal(sig);
    if (!ok) throw std::invalid_argument("imu.signal: " + ok.error().message);
    FrameLayout* f = nullptr;
    for (FrameLayout& existing : frames_) {
      if (existing.id == sig.frame_id && existing.extended == sig.extended) f = &existing;
    }
    if (!f) f = &frames_.emplace_back(FrameLayout{sig.frame_id, sig.extended, {}});
    f->signals.push_back(k);
  }
  // The sample frame goes last.
  for (size_t i = 0; i + 1 < frames_.size(); ++i) {
    if (frames_[i].id == imu.sample_frame) {
      FrameLayout last = frames_[i];
      frames_.erase(frames_.begin() + static_cast<long>(i));
      frames_.push_back(last);
      break;
    }
  }
}

double ImuStream::quantity_value(const ImuSample& s, Quantity q, int counter_bits,
                                 bool counter_signed, double scale, double offset) const {
  switch (q) {
    case Quantity::acc_x:
      return s.acc_mps2.x();
    case Quantity::acc_y:
      return s.acc_mps2.y();
    case Quantity::acc_z:
      return s.acc_mps2.z();
    case Quantity::gyro_x:
      return s.gyro_radps.x();
    case Quantity::gyro_y:
      return s.gyro_radps.y();
    case Quantity::gyro_z:
      return s.gyro_radps.z();
    case Quantity::temperature:
      return s.temperature_c;
    case Quantity::counter:
      return wrapped_counter(s.index, counter_bits, counter_signed) * scale + offset;
  }
  return 0.0;
}

std::vector<protocol::CanFrame> ImuStream::can_frames(const ImuSample& s) const {
  std::vector<protocol::CanFrame> out;
  out.reserve(frames_.size());
  for (const FrameLayout& f : frames_) {
    protocol::CanFrame frame;
    frame.id = f.id;
    frame.extended = f.extended;
    for (size_t k : f.signals) {
      const protocol::CanSignalSpec& sig = signals_[k];
      protocol::insert_signal(
          frame, sig,
          quantity_value(s, sig.quantity, sig.length, sig.is_signed, sig.scale, sig.offset));
    }
    out.push_back(frame);
  }
  return out;
}

ImuStream::Fate ImuStream::draw_fate(uint64_t& how) {
  const double r = percent_draw(fault_rng_);
  how = fault_rng_();
  if (r < loss_percent_) return Fate::lose;
  if (r < loss_percent_ + corrupt_percent_) return Fate::corrupt;
  return Fate::send;
}

void ImuStream::append_slcan(const ImuSample& s, std::string& out) {
  ++counters_.samples;
  std::optional<uint16_t> ts;
  if (timestamps_) {
    const auto ms =
        static_cast<uint64_t>(std::floor(static_cast<double>(s.index) * 1000.0 / rate_hz_));
    ts = static_cast<uint16_t>(ms % protocol::kSlcanTimestampWrapMs);
  }
  for (const protocol::CanFrame& frame : can_frames(s)) {
    uint64_t how = 0;
    const Fate fate = draw_fate(how);
    if (fate == Fate::lose) {
      ++counters_.lost;
      continue;
    }
    std::string line = protocol::encode_slcan(frame, ts);
    if (fate == Fate::corrupt) {
      ++counters_.corrupted;
      // line = letter, id, dlc, data, [ts], '\r'. Characters 1 … size−2 are hex or the dlc.
      if (how % 2 == 0) {
        const size_t body = line.size() - 2;  // excluding the letter and '\r'
        const size_t pos = 1 + static_cast<size_t>((how / 2) % body);
        line[pos] = corrupt_hex_char(line[pos]);
      } else {
        line.erase(line.size() - 2, 1);  // one character short of what the dlc says
      }
    } else {
      ++counters_.frames;
    }
    out += line;
  }
}

std::vector<protocol::CanFrame> ImuStream::socketcan_frames(const ImuSample& s) {
  ++counters_.samples;
  std::vector<protocol::CanFrame> out;
  for (const protocol::CanFrame& frame : can_frames(s)) {
    uint64_t how = 0;
    if (draw_fate(how) == Fate::lose) {
      ++counters_.lost;
      continue;
    }
    ++counters_.frames;
    out.push_back(frame);
  }
  return out;
}

void ImuStream::append_serial(const ImuSample& s, std::string& out) {
  ++counters_.samples;
  const protocol::SerialFrameSpec& spec = *imu_.serial_frame;
  protocol::QuantityValues values{};
  for (int q = 0; q < protocol::kQuantityCount; ++q) {
    values[q] = quantity_value(s, static_cast<Quantity>(q), 16, false, 1.0, 0.0);
  }
  for (const protocol::SerialField& f : spec.fields) {
    if (f.quantity != Quantity::counter) continue;
    bool is_signed = false;
    const int bits = field_bits(f.type, is_signed);
    values[static_cast<int>(Quantity::counter)] =
        quantity_value(s, Quantity::counter, bits, is_signed, f.scale, 0.0);
  }
  std::vector<uint8_t> bytes = protocol::encode_serial_frame(spec, values);
  uint64_t how = 0;
  const Fate fate = draw_fate(how);
  if (fate == Fate::lose) {
    ++counters_.lost;
    return;
  }
  if (fate == Fate::corrupt) {
    ++counters_.corrupted;
    const size_t first = spec.sync.size();
    const size_t span =
        bytes.size() - first - static_cast<size_t>(protocol::checksum_size(spec.checksum));
    if (span > 0) bytes[first + (how % span)] ^= 0x5A;
  } else {
    ++counters_.frames;
  }
  out.append(reinterpret_cast<const char*>(bytes.data()), bytes.size());
}

}  // namespace calstand::sim
