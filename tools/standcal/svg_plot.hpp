#pragma once
// A small SVG line-chart writer for standcal's figures (allan, sensitivity) and the EKF
// convergence figure of docs/noise-and-ekf.md: panels on a grid, linear or log axes, lines
// with dash patterns and markers, filled confidence bands, and a legend laid out below each
// plot in as many columns as fit its width (never beside it, so it cannot squeeze the plot).
// No external program: the SVG is written here, so that the figures need nothing installed
// and the tests can parse them.
//
// Every series, band and legend carries a class (and the series a data-label) so that a reader
// or a test can find them: <path class="series" data-label=…>, <path class="band" …>,
// <g class="legend"> with its <rect class="legend-box">.
#include <string>
#include <utility>
#include <vector>

namespace calstand::standcal::svg {

enum class Marker { none, circle, square, triangle, diamond };

struct Style {
  Style() = default;
  Style(std::string colour_, std::string dash_ = "", double width_ = 1.5, bool line_ = true,
        Marker marker_ = Marker::none)
      : colour(std::move(colour_)),
        dash(std::move(dash_)),
        width(width_),
        line(line_),
        marker(marker_) {}
  std::string colour = "#000000";
  std::string dash;  // SVG stroke-dasharray, "" = solid
  double width = 1.5;
  bool line = true;  // false: markers only
  Marker marker = Marker::none;
};

// A polyline. Points that are not finite, or not > 0 on a log axis, break the line.
struct Series {
  Series() = default;
  Series(std::string label_, Style style_) : label(std::move(label_)), style(std::move(style_)) {}
  std::string label;  // data-label; shown in the legend unless Panel::legend is given
  Style style;
  std::vector<double> x, y;
  bool sets_range = true;  // false: drawn (clipped to the plot) but not fitted into the axes
};

// A filled area between lo and hi (a confidence band), drawn under the series.
struct Band {
  Band() = default;
  Band(std::string label_, std::string colour_)
      : label(std::move(label_)), colour(std::move(colour_)) {}
  std::string label;
  std::string colour;
  double opacity = 0.18;
  std::vector<double> x, lo, hi;
};

struct LegendEntry {
  LegendEntry() = default;
  LegendEntry(std::string label_, Style style_, bool band_ = false)
      : label(std::move(label_)), style(std::move(style_)), band(band_) {}
  std::string label;
  Style style;
  bool band = false;  // draw a filled swatch in style.colour
};

struct Panel {
  std::string title, x_label, y_label;
  bool log_x = false, log_y = true;
  std::vector<Band> bands;
  std::vector<Series> series;
  // Empty: one entry per series with a label, in order.
  std::vector<LegendEntry> legend;
};

struct Figure {
  std::string title;
  int columns = 2;             // panels per row
  double panel_width = 600.0;  // px, the whole panel including its margins
  double plot_height = 300.0;  // px, the plot area alone
  std::vector<Panel> panels;
};

// Ten colours that are told apart easily, also by most colour-blind readers (Tableau 10).
extern const char* const kPalette[10];

// The whole document (<?xml …?><svg …>…</svg>). Throws std::invalid_argument when a
// series' x and y (or a band's x, lo, hi) differ in length.
std::string render(const Figure& figure);

// Estimated width in px of `text` at `font_px` (sans-serif, 0.6 em per character: a
// slight overestimate for proportional fonts, so that what is laid out to fit does fit).
double text_width_px(const std::string& text, double font_px);

}  // namespace calstand::standcal::svg
