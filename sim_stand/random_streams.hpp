#pragma once
// Independent, reproducible random streams of the simulator.
//
// Every source of randomness (one IMU noise process, one axis's move errors, the CAN fault
// draws, …) owns its own std::mt19937_64, seeded with
//     stream_seed = splitmix64(seed XOR splitmix64(stream_id))
// where stream_id is a fixed constant of that source (the StreamId values below, plus the
// axis index for per-axis streams). A stream draws a fixed number of values per event (per IMU
// sample, per move, per CAN frame), so what one stream emits depends only on the seed and the
// event count, never on what the other streams did or on wall-clock timing. Normal deviates
// come from std::normal_distribution: identical for the same binary and standard library.

#include <cstdint>
#include <random>

namespace calstand::sim {

enum class StreamId : uint64_t {
  acc_white = 1,
  acc_bias_instability = 2,
  acc_random_walk = 3,
  gyro_white = 4,
  gyro_bias_instability = 5,
  gyro_random_walk = 6,
  can_faults = 7,
  modbus_faults = 8,
  axis_move_error = 100,     // + axis index
  axis_encoder_noise = 200,  // + axis index
};

inline uint64_t splitmix64(uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

inline uint64_t stream_seed(uint64_t seed, StreamId id, uint64_t index = 0) {
  return splitmix64(seed ^ splitmix64(static_cast<uint64_t>(id) + index));
}

inline std::mt19937_64 make_stream(uint64_t seed, StreamId id, uint64_t index = 0) {
  return std::mt19937_64(stream_seed(seed, id, index));
}

// A standard normal deviate; a fresh distribution per call so that no cached second value
// carries over between events (each event draws an exact, known number of engine outputs).
inline double standard_normal(std::mt19937_64& engine) {
  std::normal_distribution<double> n(0.0, 1.0);
  return n(engine);
}

// Uniform in [0, 100): compared against a percentage.
inline double percent_draw(std::mt19937_64& engine) {
  return std::uniform_real_distribution<double>(0.0, 100.0)(engine);
}

}  // namespace calstand::sim
