#include "session/session_result.hpp"

#include <cmath>

#include "calibration/calibrate.hpp"
#include "common/version.hpp"
#include "formats/result_json.hpp"

namespace calstand::daemon {

using calibration::AttitudeSource;
using calibration::Method;

// With the git describe: a record names the exact build that made it.
const char* software_version() {
  static const std::string text = version_text();
  return text.c_str();
}

namespace {

calibration::CalibrationResult solve(const calibration::Positions& positions, Method method,
                                     AttitudeSource angles, const calibration::Site& site) {
  calibration::SolveOptions opt;
  opt.method = method;
  opt.angles = angles;
  opt.site = site;
  opt.latitude_known = true;  // standd.toml always gives the site's latitude
  return calibration::calibrate(positions, opt);
}

// A triad the plan leaves out of `calibrate` is not solved: its steps were not designed for it
// (a static plan sees the gyroscopes only through Earth rate, and a solve of that returns
// numbers with sigmas that mean nothing), so result.json says so instead.
void leave_out_uncalibrated(calibration::CalibrationResult& r, const StepProgram& program) {
  const auto left_out = [] {
    calibration::TriadEstimate t;
    t.identifiable = false;
    t.reason = "the plan's calibrate list leaves it out";
    return t;
  };
  if (!program.calibrate_accelerometer) r.accelerometer = left_out();
  if (!program.calibrate_gyroscope) r.gyroscope = left_out();
}

void judge(const calibration::TriadEstimate& t, const std::string& triad,
           const plans::TriadLimits& limits, SolvedSession& out) {
  for (const LimitGroup& group : limit_groups(limits)) {
    if (!group.value) continue;
    const double limit = *group.value;
    for (int i = group.first; i < group.end; ++i) {
      nlohmann::json p = {
          {"triad", triad}, {"parameter", calibration::kParameterNames[i]}, {"limit", limit}};
      bool ok = false;
      if (t.identifiable && t.estimated[i]) {
        p["value"] = t.theta[i];
        p["sigma"] = t.sigma[i];
        ok = std::abs(t.theta[i]) <= limit;
      } else {
        p["value"] = nullptr;
        p["sigma"] = nullptr;
      }
      p["pass"] = ok;
      if (!ok && out.pass) {
        out.pass = false;
        out.reason = triad + "." + calibration::kParameterNames[i] +
                     (t.identifiable && t.estimated[i] ? " outside its limit" : " not estimated");
      }
      out.parameters.push_back(p);
    }
  }
}

}  // namespace

SolvedSession solve_session(const calibration::Positions& all_positions, const StepProgram& program,
                            const calibration::Site& site) {
  // Noise recordings (record = "allan") are kept on disk but are not calibration rows.
  calibration::Positions positions;
  for (const auto& p : all_positions) {
    const auto i = static_cast<size_t>(p.index);
    if (!(i < program.steps.size() && program.steps[i].allan_record)) positions.push_back(p);
  }
  SolvedSession out;
  out.parameters = nlohmann::json::array();
  auto main = solve(positions, Method::nonlinear, AttitudeSource::encoder, site);
  leave_out_uncalibrated(main, program);
  out.result = formats::to_json(main);
  nlohmann::json variants = nlohmann::json::array();
  for (Method m : {Method::linear, Method::vector}) {
    for (AttitudeSource a : {AttitudeSource::encoder, AttitudeSource::commanded}) {
      auto r = solve(positions, m, a, site);
      leave_out_uncalibrated(r, program);
      nlohmann::json v = {{"method", formats::method_name(m)},
                          {"angles", formats::angles_name(a)},
                          {"accelerometer", formats::triad_to_json(r.accelerometer)},
                          {"gyroscope", formats::triad_to_json(r.gyroscope)}};
      variants.push_back(std::move(v));
    }
  }
  out.result["variants"] = std::move(variants);
  if (program.limits.accelerometer && program.calibrate_accelerometer)
    judge(main.accelerometer, "accelerometer", *program.limits.accelerometer, out);
  if (program.limits.gyroscope && program.calibrate_gyroscope)
    judge(main.gyroscope, "gyroscope", *program.limits.gyroscope, out);
  return out;
}

nlohmann::json make_record(const RecordInfo& i, const nlohmann::json& parameters) {
  return {{"id", i.id},
          {"dut", i.dut},
          {"label", i.label},
          {"station", i.station},
          {"software_version", software_version()},
          {"config_sha256", i.config_sha256},
          {"plan", i.plan_name},
          {"started", i.started_utc},
          {"ended", i.ended_utc},
          {"outcome", i.outcome},
          {"reason", i.reason},
          {"steps_done", i.steps_done},
          {"steps", i.steps},
          {"parameters", parameters.is_null() ? nlohmann::json::array() : parameters}};
}

}  // namespace calstand::daemon
