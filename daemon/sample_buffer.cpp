#include "daemon/sample_buffer.hpp"

namespace calstand::daemon {

void SampleBuffer::push(const drivers::ImuSample& s) {
  std::lock_guard lock(mutex_);
  window_.push_back(s);
  if (window_.size() > capacity_) window_.pop_front();
  if (recording_on_) recording_.push_back(s);
  last_t_ns_ = s.t_ns;
  ++total_;
  // A source reports an error when its stream stops; a sample means it flows again (a
  // reopened adapter), and the error is no longer the state of the IMU.
  error_.reset();
}

void SampleBuffer::report_error(const std::string& message) {
  std::lock_guard lock(mutex_);
  error_ = message;
}

std::vector<drivers::ImuSample> SampleBuffer::window_since(int64_t t_ns) const {
  std::lock_guard lock(mutex_);
  std::vector<drivers::ImuSample> out;
  for (auto it = window_.rbegin(); it != window_.rend() && it->t_ns >= t_ns; ++it)
    out.push_back(*it);
  return {out.rbegin(), out.rend()};
}

void SampleBuffer::begin_recording() {
  std::lock_guard lock(mutex_);
  recording_.clear();
  recording_on_ = true;
}

std::vector<drivers::ImuSample> SampleBuffer::take_recording() {
  std::lock_guard lock(mutex_);
  recording_on_ = false;
  return std::move(recording_);
}

int64_t SampleBuffer::last_sample_t_ns() const {
  std::lock_guard lock(mutex_);
  return last_t_ns_;
}

std::optional<drivers::ImuSample> SampleBuffer::last_sample() const {
  std::lock_guard lock(mutex_);
  if (window_.empty()) return std::nullopt;
  return window_.back();
}

uint64_t SampleBuffer::total_samples() const {
  std::lock_guard lock(mutex_);
  return total_;
}

std::optional<std::string> SampleBuffer::last_error() const {
  std::lock_guard lock(mutex_);
  return error_;
}

void SampleBuffer::clear_error() {
  std::lock_guard lock(mutex_);
  error_.reset();
}

}  // namespace calstand::daemon
