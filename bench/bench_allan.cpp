// Allan deviation throughput (docs/performance.md: `standcal allan` on 10⁷ samples × 6 channels
// under 1 s). The end-to-end figure with file mapping and peak memory is bench/allan_memory.sh;
// this measures the library on a table already in memory.
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "calibration/noise/allan.hpp"
#include "calibration/noise/noise_fit.hpp"

using namespace calstand::noise;

namespace {

std::vector<double> table(std::size_t rows) {
  std::mt19937_64 rng(1);
  std::normal_distribution<double> g(0.0, 1e-2);
  std::vector<double> t(rows * 7);
  for (std::size_t i = 0; i < rows; ++i) {
    t[i * 7] = static_cast<double>(i) * 1e-3;
    for (int c = 1; c < 7; ++c)
      t[i * 7 + static_cast<std::size_t>(c)] = g(rng) + (c == 3 ? 9.81 : 0.0);
  }
  return t;
}

// Six channels of an (N, 7) table, as standcal allan runs them (2 channels a pass).
void BM_AllanSixChannels(benchmark::State& state) {
  const auto rows = static_cast<std::size_t>(state.range(0));
  const std::vector<double> t = table(rows);
  AllanOptions o;
  o.columns_per_pass = static_cast<std::size_t>(state.range(1));
  for (auto _ : state) {
    auto curves = overlapping_adev_columns(t.data(), rows, 7, {1, 2, 3, 4, 5, 6}, 1000.0, o);
    benchmark::DoNotOptimize(curves);
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()) * static_cast<int64_t>(rows) *
                          6);
}
BENCHMARK(BM_AllanSixChannels)
    ->Args({1 << 20, 2})
    ->Args({10000000, 1})
    ->Args({10000000, 2})
    ->Args({10000000, 6})
    ->Unit(benchmark::kMillisecond);

// The streaming variant (per sample, all τ up to max_m): the price of bounded memory.
void BM_AllanStreaming(benchmark::State& state) {
  const auto rows = static_cast<std::size_t>(state.range(0));
  const std::vector<double> t = table(rows);
  for (auto _ : state) {
    StreamingAllan s(1000.0, rows / 4);
    s.add(t.data() + 1, rows, 7);
    benchmark::DoNotOptimize(s.curve());
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()) * static_cast<int64_t>(rows));
}
BENCHMARK(BM_AllanStreaming)->Arg(1 << 20)->Unit(benchmark::kMillisecond);

void BM_NoiseFit(benchmark::State& state) {
  const std::vector<double> t = table(1 << 20);
  const AllanCurve c = overlapping_adev(t.data() + 1, 1 << 20, 7, 1000.0);
  for (auto _ : state) {
    AllanCurve copy = c;
    benchmark::DoNotOptimize(fit_noise_model(copy));
  }
}
BENCHMARK(BM_NoiseFit)->Unit(benchmark::kMicrosecond);

}  // namespace
BENCHMARK_MAIN();
