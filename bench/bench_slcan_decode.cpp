// SLCAN text → CAN frames → IMU samples, on one core (docs/performance.md: ≥ 5 M frames/s).
//
// The stream is what an SLCAN adapter sends for a typical IMU: per sample an accelerometer
// frame and a gyroscope frame (8 data bytes each, Intel int16/int32 and Motorola signals) and a
// status frame with temperature and counter, each line with a 4-digit timestamp. The parser is
// fed in 4 KiB reads, as the driver gets them from the tty.
#include <benchmark/benchmark.h>

#include <random>
#include <string>
#include <vector>

#include "protocol/can_signal.hpp"
#include "protocol/sample_assembler.hpp"
#include "protocol/slcan.hpp"

namespace {

using namespace calstand::protocol;

CanSignalSpec sig(Quantity q, uint32_t id, int start, int len, ByteOrder o, bool s, double scale) {
  CanSignalSpec c;
  c.quantity = q;
  c.frame_id = id;
  c.start_bit = start;
  c.length = len;
  c.byte_order = o;
  c.is_signed = s;
  c.scale = scale;
  return c;
}

std::vector<CanSignalSpec> signal_map() {
  return {sig(Quantity::acc_x, 0x101, 0, 21, ByteOrder::little, true, 1e-5),
          sig(Quantity::acc_y, 0x101, 21, 21, ByteOrder::little, true, 1e-5),
          sig(Quantity::acc_z, 0x101, 42, 21, ByteOrder::little, true, 1e-5),
          sig(Quantity::gyro_x, 0x102, 7, 16, ByteOrder::big, true, 1e-5),
          sig(Quantity::gyro_y, 0x102, 23, 16, ByteOrder::big, true, 1e-5),
          sig(Quantity::gyro_z, 0x102, 39, 16, ByteOrder::big, true, 1e-5),
          sig(Quantity::temperature, 0x103, 0, 16, ByteOrder::little, true, 0.01),
          sig(Quantity::counter, 0x103, 16, 16, ByteOrder::little, false, 1.0)};
}

// ~1 MiB of SLCAN text: n_samples × 3 frames.
std::string make_stream(int n_samples) {
  std::mt19937 rng(1);
  std::string s;
  const auto sigs = signal_map();
  for (int k = 0; k < n_samples; ++k) {
    CanFrame f[3] = {
        {0x101, false, false, 8, {}}, {0x102, false, false, 8, {}}, {0x103, false, false, 8, {}}};
    for (const CanSignalSpec& c : sigs) {
      const double v = c.quantity == Quantity::counter
                           ? k % 65536
                           : (static_cast<int>(rng() % 2000) - 1000) * c.scale;
      insert_signal(f[c.frame_id - 0x101], c, v);
    }
    for (int i = 0; i < 3; ++i) s += encode_slcan(f[i], static_cast<uint16_t>((3 * k + i) % 60000));
  }
  return s;
}

const std::string& stream() {
  static const std::string s = make_stream(12000);  // 36,000 frames
  return s;
}

void BM_SlcanParse(benchmark::State& state) {
  const std::string& text = stream();
  uint64_t frames = 0;
  for (auto _ : state) {
    SlcanParser parser;
    for (size_t i = 0; i < text.size(); i += 4096) {
      parser.feed(std::string_view(text).substr(i, 4096));
      for (SlcanItem it = parser.next(); it.kind != SlcanKind::need_more; it = parser.next()) {
        benchmark::DoNotOptimize(it.frame.data);
      }
    }
    frames += parser.counters().frames;
  }
  state.SetItemsProcessed(static_cast<int64_t>(frames));
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * text.size()));
}
BENCHMARK(BM_SlcanParse)->Unit(benchmark::kMillisecond);

// The acquisition path: parse, extract every signal, assemble samples.
void BM_SlcanParseAndExtract(benchmark::State& state) {
  const std::string& text = stream();
  uint64_t frames = 0, samples = 0;
  for (auto _ : state) {
    SlcanParser parser;
    SampleAssembler assembler(signal_map(), 0x103);
    for (size_t i = 0; i < text.size(); i += 4096) {
      parser.feed(std::string_view(text).substr(i, 4096));
      for (SlcanItem it = parser.next(); it.kind != SlcanKind::need_more; it = parser.next()) {
        if (it.kind != SlcanKind::frame) continue;
        if (auto s = assembler.on_frame(it.frame)) {
          benchmark::DoNotOptimize(s->values);
          ++samples;
        }
      }
    }
    frames += parser.counters().frames;
    if (assembler.counters().lost != 0) state.SkipWithError("decoded stream lost samples");
  }
  state.SetItemsProcessed(static_cast<int64_t>(frames));
  state.counters["samples"] = static_cast<double>(samples);
}
BENCHMARK(BM_SlcanParseAndExtract)->Unit(benchmark::kMillisecond);

void BM_ExtractSignal(benchmark::State& state) {
  const auto sigs = signal_map();
  CanFrame f{0x102, false, false, 8, {1, 2, 3, 4, 5, 6, 7, 8}};
  for (auto _ : state) {
    double sum = 0;
    for (const CanSignalSpec& s : sigs) sum += extract_signal(f, s);
    benchmark::DoNotOptimize(sum);
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * sigs.size()));
}
BENCHMARK(BM_ExtractSignal);

}  // namespace

BENCHMARK_MAIN();
