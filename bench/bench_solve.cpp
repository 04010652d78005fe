// `standcal solve` on 1,000 positions (docs/performance.md: under 10 ms).
//
// BM_Calibrate:      calibration::calibrate() on positions already in memory, both triads.
// BM_SolveCsvFile:   what `standcal solve FILE --json -` does after argument parsing: read the
//                    file, parse positions.csv, calibrate, build result.json and dump it.
// BM_ParsePositions: the parse alone, for the breakdown.
// The positions: MEMS-size truth, 500 static rows at random attitudes and 500 rate steps
// (0.3–1.5 rad/s about random body directions), noisy means with *_std and samples, so the
// accelerometer fits 500 rows and the gyroscope 500 (its static rows do not resolve Earth
// rate and are left out). bench/solve_cli.sh times the binary itself.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <random>
#include <stdexcept>
#include <string>

#include "calibration/calibrate.hpp"
#include "config/read_text_file.hpp"
#include "formats/positions_csv.hpp"
#include "formats/result_json.hpp"

using namespace calstand;

namespace {

constexpr double kLat = 50.45, kG = 9.81;

calibration::Positions make_positions(int n) {
  std::mt19937_64 rng(42);
  std::normal_distribution<double> N(0.0, 1.0);
  Eigen::Matrix3d Ma, Mg;
  Ma << 0.012, 0.002, -0.003, 0.001, -0.015, 0.004, -0.002, 0.003, 0.018;
  Mg << -0.011, 0.003, 0.002, -0.004, 0.016, -0.001, 0.002, 0.004, -0.013;
  const Eigen::Vector3d Ba(0.06, -0.09, 0.11), Bg(0.012, -0.018, 0.015);
  const double acc_std = 0.02, gyro_std = 0.005;
  const int samples = 1000;
  const Eigen::Vector3d earth = calibration::earth_rate_enu_radps(kLat);
  calibration::Positions out;
  for (int i = 0; i < n; ++i) {
    calibration::Position p;
    p.index = i;
    p.samples = samples;
    p.kind = i % 2 ? calibration::StepKind::rate_step : calibration::StepKind::static_step;
    p.q_encoder = calibration::normalized({N(rng), N(rng), N(rng), N(rng)});
    p.q_commanded = p.q_encoder;
    const Eigen::Matrix3d A = calibration::dcm_from_quaternion(p.q_encoder);
    Eigen::Vector3d w = A * earth;
    if (p.kind == calibration::StepKind::rate_step) {
      Eigen::Vector3d s(N(rng), N(rng), N(rng));
      s *= (0.3 + 1.2 * (static_cast<double>(i % 7) / 6.0)) / s.norm();
      p.rate_body_radps = s;
      w = calibration::rate_step_reference_body_radps(A, s, kLat);
    }
    const Eigen::Vector3d f = A * Eigen::Vector3d(0, 0, kG);
    const Eigen::Vector3d na(N(rng), N(rng), N(rng)), ng(N(rng), N(rng), N(rng));
    p.acc_mean_mps2 =
        (Eigen::Matrix3d::Identity() + Ma) * f + Ba + na * acc_std / std::sqrt(samples);
    p.gyro_mean_radps =
        (Eigen::Matrix3d::Identity() + Mg) * w + Bg + ng * gyro_std / std::sqrt(samples);
    p.acc_std_mps2 = Eigen::Vector3d::Constant(acc_std);
    p.gyro_std_radps = Eigen::Vector3d::Constant(gyro_std);
    out.push_back(p);
  }
  return out;
}

calibration::SolveOptions options(calibration::Method m) {
  calibration::SolveOptions o;
  o.method = m;
  o.site.latitude_deg = kLat;
  o.site.gravity_mps2 = kG;
  o.latitude_known = true;
  return o;
}

// A 1,000-row positions.csv in a temporary file, removed at exit.
struct CsvFile {
  std::string path;
  std::string text;
  explicit CsvFile(int n) {
    text = formats::write_positions_csv(make_positions(n), {});
    char tmpl[] = "/tmp/bench_solve_XXXXXX";
    const int fd = mkstemp(tmpl);
    if (fd < 0) throw std::runtime_error("mkstemp");
    close(fd);
    path = tmpl;
    std::ofstream(path) << text;
  }
  ~CsvFile() { std::remove(path.c_str()); }
};

void BM_Calibrate(benchmark::State& state) {
  const auto positions = make_positions(static_cast<int>(state.range(0)));
  const auto o = options(static_cast<calibration::Method>(state.range(1)));
  for (auto _ : state) {
    auto r = calibration::calibrate(positions, o);
    benchmark::DoNotOptimize(r);
  }
  state.SetLabel(formats::method_name(o.method));
}
BENCHMARK(BM_Calibrate)
    ->Args({1000, static_cast<int>(calibration::Method::nonlinear)})
    ->Args({1000, static_cast<int>(calibration::Method::linear)})
    ->Args({1000, static_cast<int>(calibration::Method::vector)})
    ->Unit(benchmark::kMillisecond);

void BM_SolveCsvFile(benchmark::State& state) {
  const CsvFile file(static_cast<int>(state.range(0)));
  const auto o = options(calibration::Method::nonlinear);
  for (auto _ : state) {
    const auto positions =
        formats::parse_positions_csv(config::read_text_file(file.path), file.path);
    const auto r = calibration::calibrate(positions, o);
    std::string doc = formats::to_json(r).dump(2);
    benchmark::DoNotOptimize(doc);
  }
}
BENCHMARK(BM_SolveCsvFile)->Arg(1000)->Unit(benchmark::kMillisecond);

void BM_ParsePositions(benchmark::State& state) {
  const CsvFile file(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    auto positions = formats::parse_positions_csv(file.text, file.path);
    benchmark::DoNotOptimize(positions);
  }
}
BENCHMARK(BM_ParsePositions)->Arg(1000)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
