// Measures what SlcanImu costs while acquiring (docs/performance.md: a 1 kHz IMU under 2 % of one
// core; 8,000 frames/s without loss). Not a unit test: a program that prints one JSON line.
//
// A writer thread plays the adapter on a pty master, writing SLCAN lines (with adapter
// timestamps) paced every millisecond; the reader is the production SlcanImu on an
// io_context in the main thread. The reader thread's CPU time (CLOCK_THREAD_CPUTIME_ID)
// divided by the wall time is its share of one core.
//
// usage: measure_slcan_acquisition FRAMES_PER_SAMPLE SAMPLE_RATE_HZ SECONDS
//   e.g. 2 1000 10   → a 1 kHz IMU with two frames a sample (2,000 frames/s)
//        8 1000 10   → 8,000 frames/s (a full classic CAN bus at 1 Mbit/s)
#include <time.h>

#include <boost/asio/io_context.hpp>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>

#include "drivers/slcan_imu.hpp"
#include "protocol/can_signal.hpp"
#include "pty_helpers.hpp"

using namespace calstand;
using protocol::Quantity;

namespace {

double thread_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

protocol::CanSignalSpec sig(Quantity q, uint32_t id, int start, int len) {
  protocol::CanSignalSpec s;
  s.quantity = q;
  s.frame_id = id;
  s.start_bit = start;
  s.length = len;
  s.scale = 1e-4;
  if (q == Quantity::counter) {
    s.is_signed = false;
    s.scale = 1.0;
  }
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: %s FRAMES_PER_SAMPLE SAMPLE_RATE_HZ SECONDS\n", argv[0]);
    return 2;
  }
  const int frames_per_sample = std::max(2, std::atoi(argv[1]));
  const int rate_hz = std::atoi(argv[2]);
  const double seconds = std::atof(argv[3]);

  // Frame 0x100: acc (3 × 16 bit) + counter; frame 0x101: gyro; frames 0x102… padding traffic
  // (other nodes on the bus), the last one of the group completes the sample.
  const uint32_t last_id = 0x100 + static_cast<uint32_t>(frames_per_sample) - 1;
  std::vector<protocol::CanSignalSpec> sigs = {
      sig(Quantity::acc_x, 0x100, 0, 16),  sig(Quantity::acc_y, 0x100, 16, 16),
      sig(Quantity::acc_z, 0x100, 32, 16), sig(Quantity::counter, 0x100, 48, 16),
      sig(Quantity::gyro_x, 0x101, 0, 16), sig(Quantity::gyro_y, 0x101, 16, 16),
      sig(Quantity::gyro_z, 0x101, 32, 16)};

  drivers::testing::OpenPty pty;
  if (!pty.ok()) return 1;
  config::ImuConfig cfg;
  cfg.device = pty.slave_path();
  cfg.can_bitrate = 1000000;
  cfg.sample_frame = last_id;
  boost::asio::io_context io;
  drivers::SlcanImu imu(cfg, sigs);
  uint64_t samples = 0;
  if (auto ok = imu.start(
          io, [&](const drivers::ImuSample&) { ++samples; }, [](const Error&) {});
      !ok) {
    std::fprintf(stderr, "%s\n", ok.error().message.c_str());
    return 1;
  }
  pty.close_slave();
  const int total = static_cast<int>(seconds * rate_hz);
  std::thread writer([&] {
    auto next = std::chrono::steady_clock::now();
    const auto period = std::chrono::nanoseconds(1'000'000'000 / rate_hz);
    for (int k = 0; k < total; ++k) {
      std::string batch;
      for (int f = 0; f < frames_per_sample; ++f) {
        protocol::CanFrame fr{0x100 + static_cast<uint32_t>(f), false, false, 8, {}};
        for (const auto& s : sigs) {
          if (s.frame_id == fr.id)
            protocol::insert_signal(fr, s, s.quantity == Quantity::counter ? k % 65536 : 0.1);
        }
        batch += protocol::encode_slcan(fr, static_cast<uint16_t>(k % 60000));
      }
      pty.write_all(batch);
      next += period;
      std::this_thread::sleep_until(next);
    }
  });
  const double cpu0 = thread_cpu_s();
  const auto t0 = std::chrono::steady_clock::now();
  while (samples < static_cast<uint64_t>(total) &&
         std::chrono::steady_clock::now() - t0 < std::chrono::duration<double>(seconds + 5.0)) {
    io.run_for(std::chrono::milliseconds(100));
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double cpu = thread_cpu_s() - cpu0;
  writer.join();
  const drivers::ImuStats st = imu.stats();
  imu.stop();
  std::printf(
      "{\"frames_per_s\": %d, \"seconds\": %.2f, \"frames\": %llu, \"samples\": %llu, "
      "\"lost\": %llu, \"errors\": %llu, \"reader_cpu_s\": %.4f, \"core_percent\": %.3f}\n",
      frames_per_sample * rate_hz, wall, static_cast<unsigned long long>(st.frames),
      static_cast<unsigned long long>(st.samples), static_cast<unsigned long long>(st.lost),
      static_cast<unsigned long long>(st.errors), cpu, 100.0 * cpu / wall);
  return st.samples == static_cast<uint64_t>(total) && st.lost == 0 ? 0 : 1;
}
