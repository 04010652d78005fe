// Plots the CSV of ekf_convergence into the SVG of docs/noise-and-ekf.md
// (docs/ekf-convergence.svg) with standcal's SVG writer (tools/standcal/svg_plot.hpp): four
// panels, five series each, every series its own colour and line or marker, legends below.
// Usage: plot_ekf_convergence IN.csv OUT.svg
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "tools/standcal/svg_plot.hpp"

namespace svg = calstand::standcal::svg;

namespace {

struct Row {
  std::string study, parameter;
  double x = 0.0;
  double values[6] = {};  // ekf_rms_err, ekf_sigma, plain_rms_err, plain_sigma, batch_rms_err,
                          // batch_sigma
};

std::vector<Row> read_rows(std::istream& in) {
  std::vector<Row> rows;
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::string field;
    Row r;
    std::getline(ss, r.study, ',');
    std::getline(ss, field, ',');
    r.x = std::stod(field);
    std::getline(ss, r.parameter, ',');
    for (double& v : r.values) {
      std::getline(ss, field, ',');
      v = field == "nan" ? NAN : std::stod(field);
    }
    rows.push_back(r);
  }
  return rows;
}

// column in Row::values, legend text, style
struct SeriesSpec {
  int column;
  const char* label;
  svg::Style style;
};

svg::Panel panel(const std::vector<Row>& rows, const std::string& study,
                 const std::string& parameter, const std::string& title, const std::string& x_label,
                 bool log_x) {
  const SeriesSpec specs[] = {
      {1, "EKF σ", {svg::kPalette[0], "", 2.0, true, svg::Marker::none}},
      {0, "EKF RMS error", {svg::kPalette[1], "", 1.0, false, svg::Marker::circle}},
      {2, "plain EKF RMS error", {svg::kPalette[2], "", 1.0, false, svg::Marker::square}},
      {5, "batch LS σ", {svg::kPalette[3], "6,3", 2.0, true, svg::Marker::none}},
      {4, "batch LS RMS error", {svg::kPalette[4], "", 1.0, false, svg::Marker::triangle}},
  };
  svg::Panel p;
  p.title = title;
  p.x_label = x_label;
  p.y_label = "σ or RMS error";
  p.log_x = log_x;
  for (const SeriesSpec& spec : specs) {
    svg::Series s{spec.label, spec.style};
    for (const Row& r : rows)
      if (r.study == study && r.parameter == parameter) {
        s.x.push_back(r.x);
        s.y.push_back(r.values[spec.column]);
      }
    p.series.push_back(std::move(s));
  }
  return p;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: plot_ekf_convergence IN.csv OUT.svg\n");
    return 2;
  }
  std::ifstream in(argv[1]);
  if (!in) {
    std::fprintf(stderr, "plot_ekf_convergence: cannot read %s\n", argv[1]);
    return 1;
  }
  const std::vector<Row> rows = read_rows(in);
  svg::Figure fig;
  fig.title =
      "EKF calibrator vs batch least squares, simulated sessions (N = 1e-3 m/s²/√Hz, K = 5e-5 "
      "m/s³/√Hz)";
  fig.panel_width = 560;
  fig.plot_height = 260;
  fig.panels.push_back(panel(rows, "steps", "bias.x", "bias.x (m/s²)", "steps", false));
  fig.panels.push_back(panel(rows, "steps", "scale_error.x", "scale_error.x", "steps", false));
  fig.panels.push_back(
      panel(rows, "steps", "nonorthogonality.xy", "nonorthogonality.xy", "steps", false));
  fig.panels.push_back(panel(rows, "dwell", "scale_error.x", "scale_error.x after 24 steps",
                             "dwell per step (s), 24 steps", true));
  std::ofstream out(argv[2]);
  out << svg::render(fig);
  if (!out) {
    std::fprintf(stderr, "plot_ekf_convergence: cannot write %s\n", argv[2]);
    return 1;
  }
  return 0;
}
