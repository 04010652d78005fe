#pragma once
// PrometheusText: builds the body of GET /metrics in the Prometheus text exposition format
// 0.0.4 (Content-Type "text/plain; version=0.0.4"). The backend declares each family once
// (`# HELP`, `# TYPE`), then adds samples; label values and help texts are escaped as the
// format requires. Metric and label names are fixed by code, so an invalid one is a
// programming error (std::invalid_argument).
//
//   PrometheusText m;
//   m.family("standd_sessions_total", "counter", "Sessions started");
//   m.sample("standd_sessions_total", 3);
//   m.family("standd_session_state", "gauge", "1 for the current session's state");
//   m.sample("standd_session_state", 1, {{"state", "moving"}});
//   return ApiReply{200, std::string(kPrometheusContentType), m.str()};

#include <initializer_list>
#include <string>
#include <string_view>
#include <utility>

namespace calstand::http {

inline constexpr std::string_view kPrometheusContentType =
    "text/plain; version=0.0.4; charset=utf-8";

class PrometheusText {
 public:
  using Labels = std::initializer_list<std::pair<std::string_view, std::string_view>>;

  // type: "counter", "gauge", "histogram", "summary" or "untyped".
  PrometheusText& family(std::string_view name, std::string_view type, std::string_view help);
  // One sample line `name{labels} value`. For histograms and summaries pass the full sample
  // name (`…_bucket` with label "le", `…_sum`, `…_count`).
  PrometheusText& sample(std::string_view name, double value, Labels labels = {});

  const std::string& str() const { return text_; }

 private:
  std::string text_;
};

// A number as the format writes it: integers without exponent, "NaN", "+Inf", "-Inf".
std::string prometheus_number(double value);

}  // namespace calstand::http
