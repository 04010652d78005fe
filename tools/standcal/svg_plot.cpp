#include "tools/standcal/svg_plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include "common/xml_escape.hpp"

namespace calstand::standcal::svg {

const char* const kPalette[10] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd",
                                  "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf"};

namespace {

// Layout in px. The left margin holds tick labels like 10⁻¹², the bottom one the x ticks and
// the x label.
constexpr double kFigureTitleH = 30.0;
constexpr double kPanelTitleH = 24.0;
constexpr double kLeft = 72.0, kRight = 18.0;
constexpr double kAxisH = 44.0;
constexpr double kLegendFont = 11.0, kLegendRowH = 17.0, kLegendPad = 6.0;
constexpr double kSwatchW = 30.0, kSwatchGap = 6.0, kLegendColGap = 14.0;

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f", v);
  return buf;
}

// One axis: data → px, and its ticks.
struct Axis {
  bool log = false;
  double lo = 0.0, hi = 1.0;      // in data units (log: decades lo, hi are exponents)
  double px0 = 0.0, px1 = 100.0;  // px of lo and hi
  bool valid(double v) const { return std::isfinite(v) && (!log || v > 0.0); }
  double px(double v) const {
    const double u = log ? std::log10(v) : v;
    return px0 + (u - lo) / (hi - lo) * (px1 - px0);
  }
};

double nice_step(double range) {
  const double raw = range / 6.0;
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 2.5, 5.0, 10.0})
    if (m * p >= raw) return m * p;
  return 10.0 * p;
}

// Fits lo, hi to the data: whole decades on a log axis, multiples of a nice step on a linear one.
void fit_range(Axis& a, double min, double max) {
  if (!(min <= max)) min = max = a.log ? 1.0 : 0.0;
  if (a.log) {
    a.lo = std::floor(std::log10(min));
    a.hi = std::ceil(std::log10(max));
    if (a.hi <= a.lo) a.hi = a.lo + 1.0;
    return;
  }
  if (max == min) {
    const double pad = min == 0.0 ? 1.0 : std::abs(min) * 0.1;
    min -= pad;
    max += pad;
  }
  const double step = nice_step(max - min);
  a.lo = std::floor(min / step + 1e-9) * step;
  a.hi = std::ceil(max / step - 1e-9) * step;
}

struct Tick {
  double value;
  std::string label;  // SVG text content (may hold a tspan)
};

std::vector<Tick> ticks(const Axis& a) {
  std::vector<Tick> out;
  if (a.log) {
    const int lo = static_cast<int>(a.lo), hi = static_cast<int>(a.hi);
    const int every = std::max(1, (hi - lo + 9) / 10);
    for (int e = lo; e <= hi; e += every)
      out.push_back({std::pow(10.0, e),
                     "10<tspan dy=\"-5\" font-size=\"8\">" + std::to_string(e) + "</tspan>"});
    return out;
  }
  const double step = nice_step(a.hi - a.lo);
  for (double v = a.lo; v <= a.hi + step * 1e-6; v += step) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g", std::abs(v) < step * 1e-6 ? 0.0 : v);
    out.push_back({v, buf});
  }
  return out;
}

// The path data of a polyline, broken where a point cannot be drawn.
std::string path_data(const Axis& ax, const Axis& ay, const std::vector<double>& x,
                      const std::vector<double>& y) {
  std::string d;
  bool pen_down = false;
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (!ax.valid(x[i]) || !ay.valid(y[i])) {
      pen_down = false;
      continue;
    }
    d += (pen_down ? " L" : (d.empty() ? "M" : " M")) + num(ax.px(x[i])) + "," + num(ay.px(y[i]));
    pen_down = true;
  }
  return d;
}

std::string marker_svg(Marker m, double x, double y, const std::string& colour) {
  const std::string fill = " fill=\"" + colour + "\"";
  switch (m) {
    case Marker::circle:
      return "<circle cx=\"" + num(x) + "\" cy=\"" + num(y) + "\" r=\"2.6\"" + fill + "/>";
    case Marker::square:
      return "<rect x=\"" + num(x - 2.5) + "\" y=\"" + num(y - 2.5) +
             "\" width=\"5\" height=\"5\" fill=\"none\" stroke=\"" + colour + "\"/>";
    case Marker::triangle:
      return "<path d=\"M" + num(x) + "," + num(y - 3.2) + " L" + num(x + 3) + "," + num(y + 2.2) +
             " L" + num(x - 3) + "," + num(y + 2.2) + " Z\"" + fill + "/>";
    case Marker::diamond:
      return "<path d=\"M" + num(x) + "," + num(y - 3.4) + " L" + num(x + 3) + "," + num(y) + " L" +
             num(x) + "," + num(y + 3.4) + " L" + num(x - 3) + "," + num(y) + " Z\"" + fill + "/>";
    case Marker::none:
      break;
  }
  return "";
}

std::string stroke_attrs(const Style& s) {
  std::string out = " fill=\"none\" stroke=\"" + s.colour + "\" stroke-width=\"" + num(s.width) +
                    "\" stroke-linejoin=\"round\"";
  if (!s.dash.empty()) out += " stroke-dasharray=\"" + s.dash + "\"";
  return out;
}

std::vector<LegendEntry> legend_of(const Panel& p) {
  if (!p.legend.empty()) return p.legend;
  std::vector<LegendEntry> out;
  for (const Band& b : p.bands)
    if (!b.label.empty()) out.push_back({b.label, Style{b.colour}, true});
  for (const Series& s : p.series)
    if (!s.label.empty()) out.push_back({s.label, s.style, false});
  return out;
}

// Entries row by row in as many columns as fit the plot's width, each column as wide as its
// widest entry; the font shrinks when even one column would not fit (a very long label).
struct LegendLayout {
  double font = kLegendFont;
  std::vector<double> col_x;  // left edge of each column, from the box's left edge
  int cols = 1, rows = 0;
  double height() const { return rows == 0 ? 0.0 : rows * kLegendRowH + 2 * kLegendPad; }
};

LegendLayout layout_legend(const std::vector<LegendEntry>& entries, double width) {
  LegendLayout l;
  if (entries.empty()) return l;
  auto entry_w = [&](const LegendEntry& e) {
    return kSwatchW + kSwatchGap + text_width_px(e.label, l.font);
  };
  double widest = 0.0;
  for (const auto& e : entries) widest = std::max(widest, entry_w(e));
  const double room = width - 2 * kLegendPad;
  if (widest > room)
    l.font = std::max(
        6.0, kLegendFont * (room - kSwatchW - kSwatchGap) / (widest - kSwatchW - kSwatchGap));
  const std::size_t n = entries.size();
  for (std::size_t cols = n; cols >= 1; --cols) {
    std::vector<double> col_w(cols, 0.0);
    for (std::size_t i = 0; i < n; ++i)
      col_w[i % cols] = std::max(col_w[i % cols], entry_w(entries[i]));
    double total = 0.0;
    l.col_x.clear();
    for (double w : col_w) {
      l.col_x.push_back(kLegendPad + total);
      total += w + kLegendColGap;
    }
    if (total - kLegendColGap <= room || cols == 1) {
      l.cols = static_cast<int>(cols);
      l.rows = static_cast<int>((n + cols - 1) / cols);
      return l;
    }
  }
  return l;
}

void check_sizes(const Panel& p) {
  for (const Series& s : p.series)
    if (s.x.size() != s.y.size())
      throw std::invalid_argument("svg: series \"" + s.label + "\": x and y differ in length");
  for (const Band& b : p.bands)
    if (b.x.size() != b.lo.size() || b.x.size() != b.hi.size())
      throw std::invalid_argument("svg: band \"" + b.label + "\": x, lo and hi differ in length");
}

// The data range of every drawable point of the panel.
void panel_ranges(const Panel& p, Axis& ax, Axis& ay) {
  constexpr double inf = std::numeric_limits<double>::infinity();
  double x0 = inf, x1 = -inf, y0 = inf, y1 = -inf;
  auto take = [&](double x, double y) {
    if (!ax.valid(x) || !ay.valid(y)) return;
    x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
  };
  for (const Series& s : p.series)
    if (s.sets_range)
      for (std::size_t i = 0; i < s.x.size(); ++i) take(s.x[i], s.y[i]);
  for (const Band& b : p.bands)
    for (std::size_t i = 0; i < b.x.size(); ++i) take(b.x[i], b.lo[i]), take(b.x[i], b.hi[i]);
  fit_range(ax, x0, x1);
  fit_range(ay, y0, y1);
}

void draw_axes(std::string& out, const Panel& p, const Axis& ax, const Axis& ay) {
  const double left = ax.px0, right = ax.px1, top = ay.px1, bottom = ay.px0;
  out += "<g class=\"axes\" font-size=\"10\" fill=\"#222\">\n";
  for (const Tick& t : ticks(ax)) {
    const double x = ax.px(t.value);
    out += "<line x1=\"" + num(x) + "\" y1=\"" + num(top) + "\" x2=\"" + num(x) + "\" y2=\"" +
           num(bottom) + "\" stroke=\"#ddd\" stroke-width=\"0.8\"/>";
    out += "<text x=\"" + num(x) + "\" y=\"" + num(bottom + 15) + "\" text-anchor=\"middle\">" +
           t.label + "</text>\n";
  }
  for (const Tick& t : ticks(ay)) {
    const double y = ay.px(t.value);
    out += "<line x1=\"" + num(left) + "\" y1=\"" + num(y) + "\" x2=\"" + num(right) + "\" y2=\"" +
           num(y) + "\" stroke=\"#ddd\" stroke-width=\"0.8\"/>";
    out += "<text x=\"" + num(left - 5) + "\" y=\"" + num(y + 4) + "\" text-anchor=\"end\">" +
           t.label + "</text>\n";
  }
  out += "<rect x=\"" + num(left) + "\" y=\"" + num(top) + "\" width=\"" + num(right - left) +
         "\" height=\"" + num(bottom - top) +
         "\" class=\"plot-area\" fill=\"none\" stroke=\"#444\"/>\n";
  out += "<text x=\"" + num((left + right) / 2) + "\" y=\"" + num(bottom + 34) +
         "\" text-anchor=\"middle\" font-size=\"11\">" + xml_escape(p.x_label) + "</text>\n";
  out += "<text transform=\"translate(" + num(left - 56) + "," + num((top + bottom) / 2) +
         ") rotate(-90)\" text-anchor=\"middle\" font-size=\"11\">" + xml_escape(p.y_label) +
         "</text>\n";
  out += "</g>\n";
}

void draw_data(std::string& out, const Panel& p, const Axis& ax, const Axis& ay,
               const std::string& clip_id) {
  out += "<g clip-path=\"url(#" + clip_id + ")\">\n";
  for (const Band& b : p.bands) {
    std::string d;
    for (std::size_t i = 0; i < b.x.size(); ++i)
      if (ax.valid(b.x[i]) && ay.valid(b.hi[i]))
        d += (d.empty() ? "M" : " L") + num(ax.px(b.x[i])) + "," + num(ay.px(b.hi[i]));
    for (std::size_t i = b.x.size(); i-- > 0;)
      if (ax.valid(b.x[i]) && ay.valid(b.lo[i]))
        d += (d.empty() ? "M" : " L") + num(ax.px(b.x[i])) + "," + num(ay.px(b.lo[i]));
    if (d.empty()) continue;
    out += "<path class=\"band\" data-label=\"" + xml_escape(b.label) + "\" d=\"" + d +
           " Z\" fill=\"" + b.colour + "\" fill-opacity=\"" + num(b.opacity) +
           "\" stroke=\"none\"/>\n";
  }
  for (const Series& s : p.series) {
    const std::string d = path_data(ax, ay, s.x, s.y);
    out += "<path class=\"series\" data-label=\"" + xml_escape(s.label) + "\" d=\"" + d + "\"" +
           stroke_attrs(s.style) + (s.style.line ? "" : " stroke-opacity=\"0\"") + "/>\n";
    if (s.style.marker == Marker::none) continue;
    out += "<g class=\"markers\" data-label=\"" + xml_escape(s.label) + "\">";
    for (std::size_t i = 0; i < s.x.size(); ++i)
      if (ax.valid(s.x[i]) && ay.valid(s.y[i]))
        out += marker_svg(s.style.marker, ax.px(s.x[i]), ay.px(s.y[i]), s.style.colour);
    out += "</g>\n";
  }
  out += "</g>\n";
}

void draw_legend(std::string& out, const std::vector<LegendEntry>& entries, const LegendLayout& l,
                 double x0, double y0, double width) {
  if (entries.empty()) return;
  out += "<g class=\"legend\">\n<rect class=\"legend-box\" x=\"" + num(x0) + "\" y=\"" + num(y0) +
         "\" width=\"" + num(width) + "\" height=\"" + num(l.height()) +
         "\" fill=\"#fafafa\" stroke=\"#ccc\"/>\n";
  for (std::size_t i = 0; i < entries.size(); ++i) {
    const LegendEntry& e = entries[i];
    const double x = x0 + l.col_x[i % static_cast<std::size_t>(l.cols)];
    const double y =
        y0 + kLegendPad +
        kLegendRowH * (static_cast<double>(i / static_cast<std::size_t>(l.cols)) + 0.5);
    if (e.band) {
      out += "<rect x=\"" + num(x) + "\" y=\"" + num(y - 5) + "\" width=\"" + num(kSwatchW) +
             "\" height=\"10\" fill=\"" + e.style.colour + "\" fill-opacity=\"0.3\"/>";
    } else {
      if (e.style.line)
        out += "<line x1=\"" + num(x) + "\" y1=\"" + num(y) + "\" x2=\"" + num(x + kSwatchW) +
               "\" y2=\"" + num(y) + "\"" + stroke_attrs(e.style) + "/>";
      out += marker_svg(e.style.marker, x + kSwatchW / 2, y, e.style.colour);
    }
    out += "<text x=\"" + num(x + kSwatchW + kSwatchGap) + "\" y=\"" + num(y + l.font * 0.35) +
           "\" font-size=\"" + num(l.font) + "\">" + xml_escape(e.label) + "</text>\n";
  }
  out += "</g>\n";
}

}  // namespace

double text_width_px(const std::string& text, double font_px) {
  std::size_t chars = 0;
  for (unsigned char c : text)
    if ((c & 0xC0) != 0x80) ++chars;  // count UTF-8 code points, not bytes
  return static_cast<double>(chars) * 0.6 * font_px;
}

std::string render(const Figure& f) {
  const int cols = std::max(1, std::min(f.columns, static_cast<int>(f.panels.size())));
  const double plot_w = f.panel_width - kLeft - kRight;
  std::vector<std::vector<LegendEntry>> legends;
  std::vector<LegendLayout> layouts;
  for (const Panel& p : f.panels) {
    check_sizes(p);
    legends.push_back(legend_of(p));
    layouts.push_back(layout_legend(legends.back(), plot_w));
  }
  // Rows of panels; a row is as tall as its tallest legend needs.
  const std::size_t n_rows =
      (f.panels.size() + static_cast<std::size_t>(cols) - 1) / static_cast<std::size_t>(cols);
  std::vector<double> row_h(n_rows, 0.0);
  for (std::size_t i = 0; i < f.panels.size(); ++i) {
    double& h = row_h[i / static_cast<std::size_t>(cols)];
    h = std::max(h, kPanelTitleH + f.plot_height + kAxisH + layouts[i].height() + 12.0);
  }
  const double top = f.title.empty() ? 8.0 : kFigureTitleH;
  double height = top;
  for (double h : row_h) height += h;
  const double width = cols * f.panel_width;

  std::string out =
      "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<svg xmlns=\"http://www.w3.org/2000/svg\" "
      "width=\"" +
      num(width) + "\" height=\"" + num(height) + "\" viewBox=\"0 0 " + num(width) + " " +
      num(height) + "\" font-family=\"sans-serif\">\n";
  out += "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  if (!f.title.empty())
    out += "<text x=\"" + num(width / 2) + "\" y=\"20\" text-anchor=\"middle\" font-size=\"14\">" +
           xml_escape(f.title) + "</text>\n";
  double row_top = top;
  for (std::size_t i = 0; i < f.panels.size(); ++i) {
    const std::size_t row = i / static_cast<std::size_t>(cols);
    if (i > 0 && i % static_cast<std::size_t>(cols) == 0) row_top += row_h[row - 1];
    const Panel& p = f.panels[i];
    const double x0 = static_cast<double>(i % static_cast<std::size_t>(cols)) * f.panel_width;
    Axis ax, ay;
    ax.log = p.log_x;
    ay.log = p.log_y;
    panel_ranges(p, ax, ay);
    ax.px0 = x0 + kLeft;
    ax.px1 = ax.px0 + plot_w;
    ay.px1 = row_top + kPanelTitleH;  // hi at the top
    ay.px0 = ay.px1 + f.plot_height;
    const std::string clip = "clip" + std::to_string(i);
    out += "<g class=\"panel\" data-index=\"" + std::to_string(i) + "\">\n";
    out += "<clipPath id=\"" + clip + "\"><rect x=\"" + num(ax.px0) + "\" y=\"" + num(ay.px1) +
           "\" width=\"" + num(plot_w) + "\" height=\"" + num(f.plot_height) + "\"/></clipPath>\n";
    out += "<text x=\"" + num(ax.px0 + plot_w / 2) + "\" y=\"" + num(row_top + 16) +
           "\" text-anchor=\"middle\" font-size=\"12\">" + xml_escape(p.title) + "</text>\n";
    draw_axes(out, p, ax, ay);
    draw_data(out, p, ax, ay, clip);
    draw_legend(out, legends[i], layouts[i], ax.px0, ay.px0 + kAxisH, plot_w);
    out += "</g>\n";
  }
  out += "</svg>\n";
  return out;
}

}  // namespace calstand::standcal::svg
