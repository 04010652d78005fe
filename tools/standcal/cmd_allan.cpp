// standcal allan SAMPLES.npy|.csv [--json OUT] [--kalibr imu.yaml] (SPEC §9).
//
// Reads the (N, 7) raw samples (t, acc_x…z, gyro_x…z), derives the sample rate from t,
// computes the overlapping Allan deviation of each of the six channels and fits the IEEE 952
// terms. NPY files are read once, in order, a chunk at a time (formats::NpyFileRows), while
// both cores sum; peak memory is the six channels' rings of cumulative sums (~0.36 of the
// file for 10⁷ rows, calibration/noise/allan.hpp) and one chunk.
// Without --json a readable table goes to stdout; `--json -` prints the document instead.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <vector>

#include "calibration/noise/allan.hpp"
#include "calibration/noise/noise_fit.hpp"
#include "common/located_error.hpp"
#include "common/read_file.hpp"
#include "formats/npy.hpp"
#include "formats/samples_csv.hpp"
#include "tools/standcal/commands.hpp"
#include "tools/standcal/output_file.hpp"

namespace calstand::standcal {
namespace {

// The raw samples: an NPY file read a chunk at a time (formats::NpyFileRows), or a CSV file
// parsed into memory.
struct Samples {
  std::unique_ptr<formats::NpyFileRows> npy;
  formats::SampleTable csv;
  std::size_t rows = 0;
  // Rows [first, first + count), 7 doubles each, valid until the next call.
  const double* read(std::size_t first, std::size_t count) const {
    return npy ? npy->read(first, count) : csv.data.data() + first * 7;
  }
};

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() &&
         s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

Samples load(const std::string& path) {
  Samples s;
  if (ends_with(path, ".csv")) {
    s.csv = formats::parse_samples_csv(read_file_or_throw(path), path);
    s.rows = s.csv.rows;
  } else {
    s.npy = std::make_unique<formats::NpyFileRows>(path);
    if (s.npy->shape().size() != 2 || s.npy->cols() != 7)
      throw LocatedError(path, 0, "shape",
                         "expected (N, 7): t, acc_x, acc_y, acc_z, gyro_x, gyro_y, gyro_z");
    s.rows = s.npy->rows();
  }
  if (s.rows < 8)
    throw LocatedError(
        path, 0, "", "need at least 8 samples for an Allan curve, found " + std::to_string(s.rows));
  return s;
}

// Rate from the first and last t; the rows in between are checked as they stream past
// (TimeCheck), in the same pass that builds the Allan sums.
double rate_from_t(const Samples& s, const std::string& path) {
  const double t0 = s.read(0, 1)[0];
  const double t1 = s.read(s.rows - 1, 1)[0];
  if (!std::isfinite(t0) || !std::isfinite(t1) || !(t1 > t0))
    throw LocatedError(path, 0, "t",
                       "the time column does not increase from the first row to the last");
  return static_cast<double>(s.rows - 1) / (t1 - t0);
}

// t must increase; gaps (a step over 1.5 nominal periods) are counted and reported: the
// Allan variance assumes equally spaced samples. Fed every chunk as it is read; rows seen
// before (a pass starting again at row 0) are skipped.
struct TimeCheck {
  const std::string* path;
  double dt;
  std::size_t checked = 0;  // rows [0, checked) done
  double last_t = 0.0;      // t of row checked − 1
  std::size_t gaps = 0;
  void rows(const double* chunk, std::size_t first, std::size_t count) {
    for (std::size_t i = std::max(first, checked); i < first + count; ++i) {
      const double t = chunk[(i - first) * 7];
      if (i > 0 && !(t > last_t))
        throw LocatedError(*path, 0, "t",
                           "row " + std::to_string(i) + ": time does not increase (" +
                               std::to_string(t) + " after " + std::to_string(last_t) + ")");
      if (i > 0 && t - last_t > 1.5 * dt) ++gaps;
      last_t = t;
      checked = i + 1;
    }
  }
};

constexpr const char* kChannels[6] = {"acc_x", "acc_y", "acc_z", "gyro_x", "gyro_y", "gyro_z"};

struct ChannelResult {
  noise::AllanCurve curve;
  noise::NoiseFit fit;
};

nlohmann::json channel_json(const ChannelResult& r) {
  nlohmann::json tau = nlohmann::json::array(), adev = nlohmann::json::array(),
                 lo = nlohmann::json::array(), hi = nlohmann::json::array();
  for (const noise::AllanPoint& p : r.curve.points) {
    tau.push_back(p.tau_s);
    adev.push_back(p.adev);
    lo.push_back(p.adev_lower);
    hi.push_back(p.adev_upper);
  }
  return {{"tau", tau},
          {"adev", adev},
          {"adev_lower", lo},
          {"adev_upper", hi},
          {"quantization", r.fit.terms.quantization},
          {"white", r.fit.terms.white},
          {"bias_instability", r.fit.terms.bias_instability},
          {"bias_instability_tau", r.fit.terms.bias_instability_tau_s},
          {"random_walk", r.fit.terms.random_walk},
          {"ramp", r.fit.terms.ramp}};
}

void write_text(std::ostream& out, const std::string& path, const std::string& what) {
  if (path == "-") {
    out << what;
    return;
  }
  write_file_replacing(path, what);
}

// Kalibr takes one value per sensor for all three axes: we give the largest axis
// (conservative: Kalibr's wiki advises inflating rather than understating noise).
std::string kalibr_yaml(const ChannelResult (&r)[6], double rate_hz, const std::string& source) {
  double acc_n = 0, acc_k = 0, gyro_n = 0, gyro_k = 0;
  for (int c = 0; c < 3; ++c) {
    acc_n = std::max(acc_n, r[c].fit.terms.white);
    acc_k = std::max(acc_k, r[c].fit.terms.random_walk);
    gyro_n = std::max(gyro_n, r[c + 3].fit.terms.white);
    gyro_k = std::max(gyro_k, r[c + 3].fit.terms.random_walk);
  }
  char buf[1024];
  std::snprintf(buf, sizeof buf,
                "# IMU noise model for Kalibr, from the Allan deviation of %s\n"
                "# (standcal allan; largest of the three axes; continuous-time densities)\n"
                "accelerometer_noise_density: %.6e  # m/s^2/sqrt(Hz)\n"
                "accelerometer_random_walk: %.6e    # m/s^3/sqrt(Hz)\n"
                "gyroscope_noise_density: %.6e      # rad/s/sqrt(Hz)\n"
                "gyroscope_random_walk: %.6e        # rad/s^2/sqrt(Hz)\n"
                "update_rate: %.6f                  # Hz\n"
                "rostopic: /imu0                    # edit to the bag's IMU topic\n",
                source.c_str(), acc_n, acc_k, gyro_n, gyro_k, rate_hz);
  return buf;
}

void print_table(std::ostream& out, const ChannelResult (&r)[6], double rate_hz, std::size_t rows,
                 std::size_t gaps) {
  char line[512];
  std::snprintf(
      line, sizeof line, "%zu samples at %.6g Hz (%.6g s)%s\n", rows, rate_hz,
      static_cast<double>(rows) / rate_hz,
      gaps ? (", " + std::to_string(gaps) + " gaps in t: results assume equal spacing").c_str()
           : "");
  out << line;
  out << "channel   white N        random walk K  bias inst. B   at tau (s)  quantization Q  ramp "
         "R\n";
  for (int c = 0; c < 6; ++c) {
    const noise::NoiseTerms& t = r[c].fit.terms;
    std::snprintf(line, sizeof line, "%-8s  %-13.4e  %-13.4e  %-13.4e  %-10.4g  %-14.4e  %.4e\n",
                  kChannels[c], t.white, t.random_walk, t.bias_instability,
                  t.bias_instability_tau_s, t.quantization, t.ramp);
    out << line;
  }
  out << "units: acc N m/s^2/sqrt(Hz), K m/s^3/sqrt(Hz), B m/s^2, Q m/s, R m/s^3;\n"
         "       gyro N rad/s/sqrt(Hz), K rad/s^2/sqrt(Hz), B rad/s, Q rad, R rad/s^2\n";
}

}  // namespace

void add_allan_command(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand(
      "allan", "Allan deviation and IEEE 952 noise terms of raw samples (SPEC §9)");
  struct Args {
    std::string samples, json_out, kalibr_out;
    double rate_hz = 0.0;
    int points_per_octave = 1;
    std::size_t columns_per_pass = 6;
    std::size_t threads = 0;
  };
  auto args = std::make_shared<Args>();
  cmd->add_option("samples", args->samples, "raw samples, NPY (N,7) or CSV")->required();
  cmd->add_option("--json", args->json_out, "write the JSON document here ('-' for stdout)");
  cmd->add_option("--kalibr", args->kalibr_out, "write a Kalibr imu.yaml here");
  cmd->add_option("--rate-hz", args->rate_hz, "sample rate (default: from the t column)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--points-per-octave", args->points_per_octave,
                  "τ grid density: 1 gives m = 1, 2, 4, …")
      ->check(CLI::Range(1, 16));
  cmd->add_option("--columns-per-pass", args->columns_per_pass,
                  "channels summed per pass over the file (memory 8 bytes/sample each)")
      ->check(CLI::Range(1, 6));
  cmd->add_option("--threads", args->threads, "worker threads (default: one per core)")
      ->check(CLI::Range(1, 64));
  cmd->callback([args, &exit_code] {
    const Samples s = load(args->samples);
    const double rate_from_file = rate_from_t(s, args->samples);
    const double rate_hz = args->rate_hz > 0.0 ? args->rate_hz : rate_from_file;
    noise::AllanOptions options;
    options.points_per_octave = args->points_per_octave;
    options.columns_per_pass = args->columns_per_pass;
    options.threads = args->threads;

    // Passes over the file, columns_per_pass channels each (default 6: one pass, the file read
    // once, a chunk at a time, so that the resident set is the channels' rings of cumulative
    // sums and one chunk).
    TimeCheck tcheck{&args->samples, 1.0 / rate_from_file};
    const noise::RowReader reader = [&](std::size_t first, std::size_t count) {
      const double* chunk = s.read(first, count);
      tcheck.rows(chunk, first, count);
      return chunk;
    };
    std::vector<noise::AllanCurve> curves;
    try {
      curves =
          noise::overlapping_adev_columns(reader, s.rows, 7, {1, 2, 3, 4, 5, 6}, rate_hz, options);
    } catch (const noise::NonFiniteSample& e) {
      throw LocatedError(args->samples, 0, kChannels[e.column - 1], e.what());
    }
    const std::size_t gaps = tcheck.gaps;
    ChannelResult results[6];
    for (int c = 0; c < 6; ++c) {
      results[c].curve = std::move(curves[static_cast<std::size_t>(c)]);
      results[c].fit = noise::fit_noise_model(results[c].curve);
    }

    if (!args->json_out.empty()) {
      nlohmann::json doc;
      doc["rate_hz"] = rate_hz;
      doc["channels"] = nlohmann::json::object();
      for (int c = 0; c < 6; ++c) doc["channels"][kChannels[c]] = channel_json(results[c]);
      write_text(std::cout, args->json_out, doc.dump(2) + "\n");
    }
    if (!args->kalibr_out.empty())
      write_text(std::cout, args->kalibr_out, kalibr_yaml(results, rate_hz, args->samples));
    if (args->json_out != "-" && args->kalibr_out != "-")
      print_table(std::cout, results, rate_hz, s.rows, gaps);
    if (gaps != 0)
      std::cerr << "standcal allan: " << args->samples << ": " << gaps
                << " gaps in t (steps over 1.5 sample periods); the Allan deviation assumes equal "
                   "spacing\n";
    exit_code = 0;
  });
}

}  // namespace calstand::standcal
