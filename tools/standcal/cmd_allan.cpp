// standcal allan SAMPLES.npy|.csv [--json OUT] [--kalibr imu.yaml] [--svg allan.svg]
// (docs/noise-and-ekf.md).
//
// Reads the (N, 7) raw samples (t, acc_x…z, gyro_x…z), derives the sample rate from t,
// computes the overlapping Allan deviation of each of the six channels and fits the IEEE 952
// terms. NPY files are read once, in order, a chunk at a time (formats::NpyFileRows), while
// both cores sum; peak memory is the six channels' rings of cumulative sums (~0.36 of the
// file for 10⁷ rows, calibration/noise/allan.hpp) and one chunk.
// Without --json a readable table goes to stdout; `--json -` prints the document instead.
// A random walk the recording is too short to resolve is said so on stderr, in the table and
// in the Kalibr file, which gets an upper bound instead of 0 (random_walk_check.hpp).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <iterator>
#include <memory>
#include <nlohmann/json.hpp>
#include <numbers>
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
#include "tools/standcal/random_walk_check.hpp"
#include "tools/standcal/svg_plot.hpp"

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
  RandomWalkCheck random_walk;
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
          {"random_walk_resolved", r.random_walk.resolved},
          {"random_walk_upper_bound", r.random_walk.resolved
                                          ? nlohmann::json(nullptr)
                                          : nlohmann::json(r.random_walk.upper_bound)},
          {"ramp", r.fit.terms.ramp}};
}

void write_text(std::ostream& out, const std::string& path, const std::string& what) {
  if (path == "-") {
    out << what;
    return;
  }
  write_file_replacing(path, what);
}

// One sensor's random walk for Kalibr: the largest of the three axes, an axis that does not
// resolve it counted with its upper bound.
struct SensorRandomWalk {
  double value = 0.0;
  std::string unresolved;  // "acc_x, acc_z", empty when every axis resolves K
  double tau_max_s = 0.0, tau_needed_s = 0.0, record_needed_s = 0.0;
};

SensorRandomWalk sensor_random_walk(const ChannelResult (&r)[6], int first) {
  SensorRandomWalk s;
  for (int c = first; c < first + 3; ++c) {
    const RandomWalkCheck& k = r[c].random_walk;
    s.value = std::max(s.value, k.resolved ? r[c].fit.terms.random_walk : k.upper_bound);
    if (k.resolved) continue;
    s.unresolved += (s.unresolved.empty() ? "" : ", ") + std::string(kChannels[c]);
    s.tau_max_s = std::max(s.tau_max_s, k.tau_max_s);
    s.tau_needed_s = std::max(s.tau_needed_s, k.tau_needed_s);
    s.record_needed_s = std::max(s.record_needed_s, k.record_needed_s);
  }
  return s;
}

// The comment block above a random walk that is an upper bound (every line a YAML comment).
std::string unresolved_comment(const char* key, const SensorRandomWalk& s, double record_s) {
  char buf[1024];
  std::snprintf(
      buf, sizeof buf,
      "# %s NOT RESOLVED (%s): an UPPER BOUND, not a measurement.\n"
      "#   The Allan deviation shows no random walk (slope +1/2) up to tau = %.4g s, the longest\n"
      "#   tau of this %.4g s recording; the bound is sqrt(3/tau) * adev_upper there. 0 would\n"
      "#   tell Kalibr the bias never drifts.\n"
      "#   To measure it, tau must reach %.4g s: record at least %.4g s at rest (longer if the\n"
      "#   true random walk is smaller).\n",
      key, s.unresolved.c_str(), s.tau_max_s, record_s, s.tau_needed_s, s.record_needed_s);
  return buf;
}

// Kalibr takes one value per sensor for all three axes: we give the largest axis
// (conservative: Kalibr's wiki advises inflating rather than understating noise).
std::string kalibr_yaml(const ChannelResult (&r)[6], double rate_hz, double record_s,
                        const std::string& source) {
  double acc_n = 0, gyro_n = 0;
  for (int c = 0; c < 3; ++c) {
    acc_n = std::max(acc_n, r[c].fit.terms.white);
    gyro_n = std::max(gyro_n, r[c + 3].fit.terms.white);
  }
  const SensorRandomWalk acc_k = sensor_random_walk(r, 0), gyro_k = sensor_random_walk(r, 3);
  std::string out;
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "# IMU noise model for Kalibr, from the Allan deviation of %s\n"
                "# (standcal allan; largest of the three axes; continuous-time densities)\n"
                "accelerometer_noise_density: %.6e  # m/s^2/sqrt(Hz)\n",
                source.c_str(), acc_n);
  out += buf;
  if (!acc_k.unresolved.empty())
    out += unresolved_comment("accelerometer_random_walk", acc_k, record_s);
  std::snprintf(buf, sizeof buf,
                "accelerometer_random_walk: %.6e    # m/s^3/sqrt(Hz)%s\n"
                "gyroscope_noise_density: %.6e      # rad/s/sqrt(Hz)\n",
                acc_k.value, acc_k.unresolved.empty() ? "" : ", upper bound", gyro_n);
  out += buf;
  if (!gyro_k.unresolved.empty())
    out += unresolved_comment("gyroscope_random_walk", gyro_k, record_s);
  std::snprintf(buf, sizeof buf,
                "gyroscope_random_walk: %.6e        # rad/s^2/sqrt(Hz)%s\n"
                "update_rate: %.6f                  # Hz\n"
                "rostopic: /imu0                    # edit to the bag's IMU topic\n",
                gyro_k.value, gyro_k.unresolved.empty() ? "" : ", upper bound", rate_hz);
  return out + buf;
}

// One warning per sensor whose random walk some axis does not resolve.
void warn_unresolved(std::ostream& err, const ChannelResult (&r)[6], double record_s,
                     const std::string& kalibr_out) {
  for (int first : {0, 3}) {
    const SensorRandomWalk s = sensor_random_walk(r, first);
    if (s.unresolved.empty()) continue;
    char buf[768];
    std::snprintf(
        buf, sizeof buf,
        "standcal allan: warning: %s random walk not resolved (%s): this %.4g s recording reaches "
        "tau = %.4g s, and measuring it needs tau >= %.4g s (a recording of at least %.4g s at "
        "rest, longer if the walk is smaller)%s\n",
        first == 0 ? "accelerometer" : "gyroscope", s.unresolved.c_str(), record_s, s.tau_max_s,
        s.tau_needed_s, s.record_needed_s,
        kalibr_out.empty() ? ""
                           : "; the Kalibr file holds its upper bound instead, marked as such");
    err << buf;
  }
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
    const RandomWalkCheck& k = r[c].random_walk;
    char walk[32];
    std::snprintf(walk, sizeof walk, k.resolved ? "%.4e" : "<%.3e",  // "<": an upper bound
                  k.resolved ? t.random_walk : k.upper_bound);
    std::snprintf(line, sizeof line, "%-8s  %-13.4e  %-13s  %-13.4e  %-10.4g  %-14.4e  %.4e\n",
                  kChannels[c], t.white, walk, t.bias_instability, t.bias_instability_tau_s,
                  t.quantization, t.ramp);
    out << line;
  }
  for (int c = 0; c < 6; ++c)
    if (!r[c].random_walk.resolved) {
      out << "K <x: not resolved by this recording, x its upper bound (see the warning)\n";
      break;
    }
  out << "units: acc N m/s^2/sqrt(Hz), K m/s^3/sqrt(Hz), B m/s^2, Q m/s, R m/s^3;\n"
         "       gyro N rad/s/sqrt(Hz), K rad/s^2/sqrt(Hz), B rad/s, Q rad, R rad/s^2\n";
}

// The fitted terms drawn as lines: one dash pattern each, in the channel's colour.
struct TermLine {
  const char* name;  // legend text
  const char* dash;
  double (*adev)(const noise::NoiseTerms&, double tau_s);
};

const TermLine kTermLines[] = {
    {"fitted model", "7,3",
     [](const noise::NoiseTerms& t, double tau) { return std::sqrt(noise::model_avar(t, tau)); }},
    {"quantization √3·Q/τ", "1,3",
     [](const noise::NoiseTerms& t, double tau) { return std::sqrt(3.0) * t.quantization / tau; }},
    {"white noise N/√τ", "3,3",
     [](const noise::NoiseTerms& t, double tau) { return t.white / std::sqrt(tau); }},
    {"bias instability 0.664·B", "10,3,2,3",
     [](const noise::NoiseTerms& t, double) {
       return std::sqrt(2.0 * std::numbers::ln2 / std::numbers::pi) * t.bias_instability;
     }},
    {"random walk K·√(τ/3)", "12,4",
     [](const noise::NoiseTerms& t, double tau) { return t.random_walk * std::sqrt(tau / 3.0); }},
    {"ramp R·τ/√2", "5,2,1,2",
     [](const noise::NoiseTerms& t, double tau) { return t.ramp * tau / std::sqrt(2.0); }},
};
constexpr const char* kBoundName = "random walk bound (not resolved)";
constexpr const char* kBoundDash = "12,3,2,3,2,3";

// One channel's band, curve and fitted-term lines, into `panel`; the roles drawn are marked in
// `used` (index into kTermLines, then the bound).
void add_channel(svg::Panel& panel, const ChannelResult& r, const char* name,
                 const std::string& colour, bool (&used)[7]) {
  svg::Band band{std::string(name) + " confidence band", colour};
  svg::Series adev{std::string(name) + " ADEV", {colour, "", 1.8, true, svg::Marker::circle}};
  for (const noise::AllanPoint& p : r.curve.points) {
    band.x.push_back(p.tau_s);
    band.lo.push_back(p.adev_lower);
    band.hi.push_back(p.adev_upper);
    adev.x.push_back(p.tau_s);
    adev.y.push_back(p.adev);
  }
  if (r.curve.points.empty()) return;
  const double tau0 = r.curve.points.front().tau_s, tau1 = r.curve.points.back().tau_s;
  std::vector<double> taus;
  for (int i = 0; i <= 64; ++i) taus.push_back(tau0 * std::pow(tau1 / tau0, i / 64.0));
  auto line = [&](const std::string& role, const char* dash, auto&& f) {
    svg::Series l{std::string(name) + " " + role, {colour, dash, 1.1, true, svg::Marker::none}};
    l.sets_range = false;
    for (double tau : taus) {
      l.x.push_back(tau);
      l.y.push_back(f(tau));
    }
    panel.series.push_back(std::move(l));
  };
  panel.bands.push_back(std::move(band));
  panel.series.push_back(std::move(adev));
  const noise::NoiseTerms& t = r.fit.terms;
  const double term_values[] = {1.0,           t.quantization, t.white, t.bias_instability,
                                t.random_walk, t.ramp};
  for (std::size_t j = 0; j < std::size(kTermLines); ++j) {
    if (!(term_values[j] > 0.0)) continue;
    used[j] = true;
    line(kTermLines[j].name, kTermLines[j].dash,
         [&](double tau) { return kTermLines[j].adev(t, tau); });
  }
  if (!r.random_walk.resolved && r.random_walk.upper_bound > 0.0) {
    used[6] = true;
    const double Kb = r.random_walk.upper_bound;
    line(kBoundName, kBoundDash, [&](double tau) { return Kb * std::sqrt(tau / 3.0); });
  }
}

// Two panels, accelerometer and gyroscope; six colours, one per channel; the legend names the
// channels by colour and the roles by dash (drawn in grey).
svg::Figure allan_figure(const ChannelResult (&r)[6], const std::string& source) {
  svg::Figure fig;
  fig.title = "Allan deviation of " + source;
  for (int first : {0, 3}) {
    svg::Panel panel;
    panel.title = first == 0 ? "accelerometer" : "gyroscope";
    panel.log_x = panel.log_y = true;
    panel.x_label = "averaging time τ (s)";
    panel.y_label = first == 0 ? "Allan deviation σ(τ) (m/s²)" : "Allan deviation σ(τ) (rad/s)";
    bool used[7] = {};
    for (int c = first; c < first + 3; ++c) {
      add_channel(panel, r[c], kChannels[c], svg::kPalette[c], used);
      panel.legend.push_back(
          {kChannels[c], {svg::kPalette[c], "", 1.8, true, svg::Marker::circle}});
    }
    const std::string grey = "#555555";
    panel.legend.push_back({"ADEV", {grey, "", 1.8, true, svg::Marker::circle}});
    panel.legend.push_back({"68 % confidence band", {grey}, true});
    for (std::size_t j = 0; j < std::size(kTermLines); ++j)
      if (used[j]) panel.legend.push_back({kTermLines[j].name, {grey, kTermLines[j].dash, 1.1}});
    if (used[6]) panel.legend.push_back({kBoundName, {grey, kBoundDash, 1.1}});
    fig.panels.push_back(std::move(panel));
  }
  return fig;
}

}  // namespace

void add_allan_command(CLI::App& app, int& exit_code) {
  auto* cmd =
      app.add_subcommand("allan", "Allan deviation and IEEE 952 noise terms of raw samples");
  struct Args {
    std::string samples, json_out, kalibr_out, svg_out;
    double rate_hz = 0.0;
    int points_per_octave = 1;
    std::size_t columns_per_pass = 6;
    std::size_t threads = 0;
  };
  auto args = std::make_shared<Args>();
  cmd->add_option("samples", args->samples, "raw samples, NPY (N,7) or CSV")->required();
  cmd->add_option("--json", args->json_out, "write the JSON document here ('-' for stdout)");
  cmd->add_option("--kalibr", args->kalibr_out, "write a Kalibr imu.yaml here");
  cmd->add_option("--svg", args->svg_out,
                  "write a plot of each channel's Allan deviation, its confidence band and the "
                  "fitted noise terms here");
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
      results[c].random_walk = check_random_walk(results[c].curve, results[c].fit);
    }
    const double record_s = static_cast<double>(s.rows) / rate_hz;

    if (!args->json_out.empty()) {
      nlohmann::json doc;
      doc["rate_hz"] = rate_hz;
      doc["channels"] = nlohmann::json::object();
      for (int c = 0; c < 6; ++c) doc["channels"][kChannels[c]] = channel_json(results[c]);
      write_text(std::cout, args->json_out, doc.dump(2) + "\n");
    }
    if (!args->kalibr_out.empty())
      write_text(std::cout, args->kalibr_out,
                 kalibr_yaml(results, rate_hz, record_s, args->samples));
    if (!args->svg_out.empty())
      write_text(std::cout, args->svg_out, svg::render(allan_figure(results, args->samples)));
    if (args->json_out != "-" && args->kalibr_out != "-" && args->svg_out != "-")
      print_table(std::cout, results, rate_hz, s.rows, gaps);
    if (gaps != 0)
      std::cerr << "standcal allan: " << args->samples << ": " << gaps
                << " gaps in t (steps over 1.5 sample periods); the Allan deviation assumes equal "
                   "spacing\n";
    warn_unresolved(std::cerr, results, record_s, args->kalibr_out);
    exit_code = 0;
  });
}

}  // namespace calstand::standcal
