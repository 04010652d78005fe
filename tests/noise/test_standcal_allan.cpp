// End to end: `standcal allan` on files numpy writes. Acceptance of issue 7:
// white noise + random walk with known N and K, 10⁶ samples → both within 10 %, and every
// Allan deviation equal to numpy's independent overlapping-ADEV computation to 1e-9.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "tests/noise/numpy_script.hpp"

namespace fs = std::filesystem;

namespace {

const std::string kStandcal = std::string(CALSTAND_BINARY_DIR) + "/tools/standcal";

using calstand::noise_test::current_test;

fs::path allan_dir() { return calstand::noise_test::scratch_dir("standcal_allan"); }

// Runs a shell command, returns its exit status; stdout+stderr go to `out`.
int run(const std::string& cmd, std::string& out) {
  const fs::path log = allan_dir() / (current_test() + ".log");
  const int rc = std::system((cmd + " >" + log.string() + " 2>&1").c_str());
  std::ifstream in(log);
  std::ostringstream ss;
  ss << in.rdbuf();
  out = ss.str();
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

nlohmann::json read_json(const fs::path& p) {
  std::ifstream in(p);
  return nlohmann::json::parse(in);
}

}  // namespace

TEST(StandcalAllan, AcceptanceWhitePlusRandomWalkAndNumpyAdev) {
  const fs::path dir = allan_dir();
  const fs::path npy = dir / "wrw.npy";
  const fs::path ref = dir / "wrw_ref.json";
  const fs::path out = dir / "wrw.json";
  const fs::path yaml = dir / "imu.yaml";
  // Per channel c: N_c = 1e-3·(1 + c/10), K_c = 1e-3·(1 + c/10) (crossover τ = 3 s at 100 Hz,
  // record 10⁴ s). Offsets like a real IMU at rest (g on acc_z, Earth rate on gyros).
  ASSERT_EQ(calstand::noise_test::run_python(allan_dir(), R"PY(
import numpy as np, json
rng = np.random.default_rng(20261212)
n, fs = 1000000, 100.0
a = np.empty((n, 7))
a[:, 0] = 1000.0 + np.arange(n) / fs
offsets = [0.01, -0.02, 9.81, 7e-5, -3e-5, 5e-5]
truth = {}
for c in range(6):
    N = 1e-3 * (1 + c / 10); K = 1e-3 * (1 + c / 10)
    white = rng.normal(0.0, N * np.sqrt(fs), n)
    walk = np.concatenate([[0.0], np.cumsum(rng.normal(0.0, K / np.sqrt(fs), n - 1))])
    a[:, 1 + c] = offsets[c] + white + walk
    truth[c] = (N, K)
np.save(')PY" + npy.string() +
                                                              R"PY(', a)
# Independent overlapping ADEV: long-double cumulative sums of the mean-removed samples,
# σ²(m) = Σ (θ[k+2m] − 2θ[k+m] + θ[k])² / (2 m² (n − 2m + 1)) for m = 1, 2, 4, … ≤ n/4.
names = ['acc_x', 'acc_y', 'acc_z', 'gyro_x', 'gyro_y', 'gyro_z']
ref = {}
for c in range(6):
    y = a[:, 1 + c].astype(np.longdouble)
    y -= y.mean()
    th = np.concatenate([[np.longdouble(0)], np.cumsum(y)])
    ms, adev = [], []
    m = 1
    while m <= n // 4:
        d = th[2*m:] - 2*th[m:-m] + th[:-2*m]
        ms.append(m); adev.append(float(np.sqrt((d*d).sum() / (2.0*m*m*(n - 2*m + 1)))))
        m *= 2
    ref[names[c]] = {'m': ms, 'adev': adev, 'N': truth[c][0], 'K': truth[c][1]}
json.dump(ref, open(')PY" + ref.string() + "', 'w'))\n"),
            0);
  std::string log;
  ASSERT_EQ(run(kStandcal + " allan " + npy.string() + " --json " + out.string() + " --kalibr " +
                    yaml.string(),
                log),
            0)
      << log;
  const nlohmann::json doc = read_json(out);
  const nlohmann::json r = read_json(ref);
  EXPECT_NEAR(doc["rate_hz"].get<double>(), 100.0, 1e-9);
  for (const char* name : {"acc_x", "acc_y", "acc_z", "gyro_x", "gyro_y", "gyro_z"}) {
    const nlohmann::json& ch = doc["channels"][name];
    for (const char* key : {"tau", "adev", "adev_lower", "adev_upper", "quantization", "white",
                            "bias_instability", "bias_instability_tau", "random_walk", "ramp"})
      EXPECT_TRUE(ch.contains(key)) << name << "." << key;
    const auto& adev = ch["adev"];
    const auto& ref_adev = r[name]["adev"];
    ASSERT_EQ(adev.size(), ref_adev.size()) << name;
    for (std::size_t i = 0; i < adev.size(); ++i) {
      const double a = adev[i].get<double>(), b = ref_adev[i].get<double>();
      EXPECT_NEAR(a, b, 1e-9 * b) << name << " m=" << r[name]["m"][i];
      EXPECT_NEAR(ch["tau"][i].get<double>(), r[name]["m"][i].get<double>() / 100.0, 1e-12);
      EXPECT_LE(ch["adev_lower"][i].get<double>(), a);
      EXPECT_GE(ch["adev_upper"][i].get<double>(), a);
    }
    // 10 % is the acceptance figure; the edf-based bound of test_noise_fit.cpp for this
    // record is below it for N (asserted there) and the same order for K.
    EXPECT_NEAR(ch["white"].get<double>() / r[name]["N"].get<double>(), 1.0, 0.10) << name;
    EXPECT_NEAR(ch["random_walk"].get<double>() / r[name]["K"].get<double>(), 1.0, 0.10) << name;
  }
  // Kalibr: the four noise fields (largest axis) and update_rate.
  std::ifstream y(yaml);
  std::ostringstream ys;
  ys << y.rdbuf();
  const std::string text = ys.str();
  auto field = [&](const std::string& key) {
    const auto at = text.find("\n" + key + ":");
    EXPECT_NE(at, std::string::npos) << key;
    return at == std::string::npos ? NAN : std::stod(text.substr(at + key.size() + 2));
  };
  auto max_of = [&](const char* a, const char* b, const char* c, const char* key) {
    return std::max({doc["channels"][a][key].get<double>(), doc["channels"][b][key].get<double>(),
                     doc["channels"][c][key].get<double>()});
  };
  EXPECT_NEAR(field("accelerometer_noise_density"), max_of("acc_x", "acc_y", "acc_z", "white"),
              1e-9);
  EXPECT_NEAR(field("accelerometer_random_walk"), max_of("acc_x", "acc_y", "acc_z", "random_walk"),
              1e-9);
  EXPECT_NEAR(field("gyroscope_noise_density"), max_of("gyro_x", "gyro_y", "gyro_z", "white"),
              1e-9);
  EXPECT_NEAR(field("gyroscope_random_walk"), max_of("gyro_x", "gyro_y", "gyro_z", "random_walk"),
              1e-9);
  EXPECT_NEAR(field("update_rate"), 100.0, 1e-6);
  // 10⁴ s with the walk crossing the white noise at τ = 3 s: resolved, nothing to warn about.
  EXPECT_EQ(log.find("not resolved"), std::string::npos) << log;
  EXPECT_EQ(text.find("NOT RESOLVED"), std::string::npos) << text;
  for (const char* name : {"acc_x", "acc_y", "acc_z", "gyro_x", "gyro_y", "gyro_z"}) {
    EXPECT_TRUE(doc["channels"][name]["random_walk_resolved"].get<bool>()) << name;
    EXPECT_TRUE(doc["channels"][name]["random_walk_upper_bound"].is_null()) << name;
  }
}

// Issue 12's acceptance: a 100 s recording cannot resolve a random walk that crosses the white
// noise at τ = √3·N/K ≈ 35 s (the τ grid stops at 20 s). The Kalibr file must not say 0 without
// a word: each random walk gets a comment naming it, the τ and the recording it needs, and an
// upper bound that the true K does not exceed; stderr warns with the same τ.
TEST(StandcalAllan, ShortRecordingSaysTheRandomWalkIsNotResolved) {
  const fs::path dir = allan_dir();
  const fs::path npy = dir / "short.npy", yaml = dir / "short.yaml", out = dir / "short.json";
  const double K = 5e-5;  // m/s³/√Hz (rad/s²/√Hz), as in the script
  ASSERT_EQ(calstand::noise_test::run_python(
                allan_dir(),
                "import numpy as np\n"
                "rng = np.random.default_rng(20261220)\n"
                "n, fs, N, K = 10000, 100.0, 1e-3, 5e-5\n"
                "a = np.empty((n, 7)); a[:, 0] = np.arange(n) / fs\n"
                "for c in range(6):\n"
                "    a[:, 1 + c] = rng.normal(0, N * np.sqrt(fs), n) + np.concatenate(\n"
                "        [[0.0], np.cumsum(rng.normal(0, K / np.sqrt(fs), n - 1))])\n"
                "a[:, 3] += 9.81\n"
                "np.save('" +
                    npy.string() + "', a)\n"),
            0);
  const fs::path err = dir / "short.stderr";
  std::string log;
  ASSERT_EQ(run("(" + kStandcal + " allan " + npy.string() + " --kalibr " + yaml.string() +
                    " --json " + out.string() + " 2>" + err.string() + ")",
                log),
            0)
      << log;
  std::ostringstream es;
  es << std::ifstream(err).rdbuf();
  const std::string warning = es.str();
  std::ostringstream ys;
  ys << std::ifstream(yaml).rdbuf();
  const std::string text = ys.str();
  const nlohmann::json doc = read_json(out);

  for (const std::string sensor : {"accelerometer", "gyroscope"}) {
    const auto at = warning.find("warning: " + sensor + " random walk not resolved");
    ASSERT_NE(at, std::string::npos) << warning;
    // "… reaches tau = 20.48 s, and measuring it needs tau >= X s …": X beyond what was reached.
    const auto reached = warning.find("reaches tau = ", at);
    const auto needs = warning.find("needs tau >= ", at);
    ASSERT_NE(reached, std::string::npos) << warning;
    ASSERT_NE(needs, std::string::npos) << warning;
    const double tau_reached = std::stod(warning.substr(reached + 14));
    const double tau_needed = std::stod(warning.substr(needs + 13));
    EXPECT_NEAR(tau_reached, 20.48, 1e-9);
    EXPECT_GE(tau_needed, 4 * tau_reached);

    // The yaml: a comment naming the term before its line, with the τ and recording needed.
    const std::string key = sensor + "_random_walk";
    const auto comment = text.find("# " + key + " NOT RESOLVED (");
    ASSERT_NE(comment, std::string::npos) << text;
    const auto line = text.find("\n" + key + ":");
    ASSERT_NE(line, std::string::npos) << text;
    EXPECT_LT(comment, line);
    const auto reach = text.find("tau must reach ", comment);
    ASSERT_NE(reach, std::string::npos) << text;
    EXPECT_NEAR(std::stod(text.substr(reach + 15)), tau_needed, 1e-3 * tau_needed);
    EXPECT_NE(text.find("record at least", comment), std::string::npos) << text;
    EXPECT_NE(text.find("UPPER BOUND", comment), std::string::npos) << text;
    // Its value: the largest axis' upper bound (the JSON's), not 0, and above the true K.
    const double value = std::stod(text.substr(line + key.size() + 2));
    double bound = 0.0;
    for (const char* axis : {"_x", "_y", "_z"}) {
      const nlohmann::json& ch =
          doc["channels"][(sensor == "gyroscope" ? "gyro" : "acc") + std::string(axis)];
      EXPECT_FALSE(ch["random_walk_resolved"].get<bool>());
      bound = std::max(bound, ch["random_walk_upper_bound"].get<double>());
    }
    EXPECT_NEAR(value, bound, 1e-6 * bound);
    EXPECT_GT(value, K);
    // Still far from meaningless: within the factor the χ² bound at 2 edf allows.
    EXPECT_LT(value, 20 * K);
  }
  // Every line is a comment or "key: value" (the comments keep the file valid YAML).
  std::istringstream lines(text);
  for (std::string l; std::getline(lines, l);)
    EXPECT_TRUE(l.rfind("#", 0) == 0 || l.find(": ") != std::string::npos) << l;
  // The table marks the bound.
  ASSERT_EQ(run(kStandcal + " allan " + npy.string() + " 2>/dev/null", log), 0);
  EXPECT_NE(log.find("K <x: not resolved"), std::string::npos) << log;
}

TEST(StandcalAllan, CsvGivesTheSameCurveAsNpy) {
  const fs::path dir = allan_dir();
  const fs::path npy = dir / "small.npy", csv = dir / "small.csv";
  ASSERT_EQ(calstand::noise_test::run_python(
                allan_dir(),
                "import numpy as np\n"
                "rng = np.random.default_rng(3)\n"
                "n = 5000\n"
                "a = rng.normal(0, 1e-2, (n, 7)); a[:, 0] = np.arange(n) / 50.0\n"
                "np.save('" +
                    npy.string() +
                    "', a)\n"
                    "cols = ['gyro_z','t','acc_x','acc_y','acc_z','gyro_x','gyro_y','extra']\n"
                    "idx = [6,0,1,2,3,4,5,0]\n"
                    "with open('" +
                    csv.string() +
                    "', 'w') as f:\n"
                    "    f.write('# provenance: numpy seed 3\\n' + ','.join(cols) + '\\n')\n"
                    "    for r in a: f.write(','.join(repr(float(r[i])) for i in idx) + '\\n')\n"),
            0);
  std::string log;
  ASSERT_EQ(run(kStandcal + " allan " + npy.string() + " --json " + (dir / "n.json").string(), log),
            0)
      << log;
  ASSERT_EQ(run(kStandcal + " allan " + csv.string() + " --json " + (dir / "c.json").string(), log),
            0)
      << log;
  const nlohmann::json a = read_json(dir / "n.json"), b = read_json(dir / "c.json");
  EXPECT_EQ(a["channels"]["gyro_z"]["adev"], b["channels"]["gyro_z"]["adev"]);
  EXPECT_EQ(a["channels"]["acc_x"]["white"], b["channels"]["acc_x"]["white"]);
  EXPECT_NEAR(a["rate_hz"].get<double>(), 50.0, 1e-9);
}

TEST(StandcalAllan, BadInputIsALocatedErrorWithExitCode1) {
  const fs::path dir = allan_dir();
  std::string log;
  {
    std::ofstream(dir / "bad.csv") << "t,acc_x,acc_y,acc_z,gyro_x,gyro_y,gyro_z\n"
                                      "0,1,2,3,4,5,6\n"
                                      "0.01,1,2,x3,4,5,6\n";
  }
  EXPECT_EQ(run(kStandcal + " allan " + (dir / "bad.csv").string(), log), 1);
  EXPECT_NE(log.find("bad.csv:3: acc_z:"), std::string::npos) << log;
  { std::ofstream(dir / "nocol.csv") << "t,acc_x,acc_y,acc_z,gyro_x,gyro_y\n0,1,2,3,4,5\n"; }
  EXPECT_EQ(run(kStandcal + " allan " + (dir / "nocol.csv").string(), log), 1);
  EXPECT_NE(log.find("nocol.csv:1: gyro_z: missing column"), std::string::npos) << log;
  ASSERT_EQ(calstand::noise_test::run_python(
                allan_dir(),
                "import numpy as np\n"
                "np.save('" +
                    (dir / "six.npy").string() +
                    "', np.zeros((100, 6)))\n"
                    "a = np.zeros((100, 7)); a[:, 0] = np.arange(100) * 0.01; a[50, 4] = np.nan\n"
                    "np.save('" +
                    (dir / "nan.npy").string() +
                    "', a)\n"
                    "a[:, 4] = 0; a[60, 0] = a[59, 0]\n"
                    "np.save('" +
                    (dir / "tback.npy").string() + "', a)\n"),
            0);
  EXPECT_EQ(run(kStandcal + " allan " + (dir / "six.npy").string(), log), 1);
  EXPECT_NE(log.find("six.npy: shape:"), std::string::npos) << log;
  EXPECT_EQ(run(kStandcal + " allan " + (dir / "nan.npy").string(), log), 1);
  EXPECT_NE(log.find("nan.npy: gyro_x:"), std::string::npos) << log;
  EXPECT_EQ(run(kStandcal + " allan " + (dir / "tback.npy").string(), log), 1);
  EXPECT_NE(log.find("tback.npy: t: row 60"), std::string::npos) << log;
  EXPECT_EQ(run(kStandcal + " allan", log), 2);  // usage
}
