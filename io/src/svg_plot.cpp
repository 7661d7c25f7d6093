#include "flatnav/io/svg_plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>

namespace flatnav::io {
namespace {

struct Range {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -std::numeric_limits<double>::infinity();
  void include(double v) {
    if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
  }
  void pad() {
    if (!(hi >= lo)) lo = 0.0, hi = 1.0;
    if (hi - lo < 1e-9) lo -= 0.5, hi += 0.5;
    const double margin = 0.05 * (hi - lo);
    lo -= margin, hi += margin;
  }
};

std::string fmt(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.6g", v);
  return buffer;
}

struct Frame {
  double left, top, width, height;
  Range x, y;
  double px(double v) const { return left + (v - x.lo) / (x.hi - x.lo) * width; }
  double py(double v) const { return top + height - (v - y.lo) / (y.hi - y.lo) * height; }
};

void equalize(Frame& f) {
  const double sx = (f.x.hi - f.x.lo) / f.width, sy = (f.y.hi - f.y.lo) / f.height;
  const double s = std::max(sx, sy);
  const double cx = 0.5 * (f.x.lo + f.x.hi), cy = 0.5 * (f.y.lo + f.y.hi);
  f.x = {cx - 0.5 * s * f.width, cx + 0.5 * s * f.width};
  f.y = {cy - 0.5 * s * f.height, cy + 0.5 * s * f.height};
}

std::string axes(const Frame& f, const Panel& panel) {
  std::string out;
  out += "<rect x='" + fmt(f.left) + "' y='" + fmt(f.top) + "' width='" + fmt(f.width) + "' height='" + fmt(f.height) +
         "' fill='white' stroke='#444'/>\n";
  for (double t : nice_ticks(f.x.lo, f.x.hi)) {
    const double x = f.px(t);
    out += "<line x1='" + fmt(x) + "' y1='" + fmt(f.top) + "' x2='" + fmt(x) + "' y2='" + fmt(f.top + f.height) +
           "' stroke='#eee'/>\n";
    out += "<text x='" + fmt(x) + "' y='" + fmt(f.top + f.height + 14) + "' font-size='11' text-anchor='middle'>" +
           fmt(t) + "</text>\n";
  }
  for (double t : nice_ticks(f.y.lo, f.y.hi)) {
    const double y = f.py(t);
    out += "<line x1='" + fmt(f.left) + "' y1='" + fmt(y) + "' x2='" + fmt(f.left + f.width) + "' y2='" + fmt(y) +
           "' stroke='#eee'/>\n";
    out += "<text x='" + fmt(f.left - 6) + "' y='" + fmt(y + 4) + "' font-size='11' text-anchor='end'>" + fmt(t) +
           "</text>\n";
  }
  out += "<text x='" + fmt(f.left) + "' y='" + fmt(f.top - 8) + "' font-size='13' font-weight='bold'>" +
         xml_escape(panel.title) + "</text>\n";
  out += "<text x='" + fmt(f.left + f.width / 2) + "' y='" + fmt(f.top + f.height + 30) +
         "' font-size='11' text-anchor='middle'>" + xml_escape(panel.x_label) + "</text>\n";
  out += "<text transform='translate(" + fmt(f.left - 48) + "," + fmt(f.top + f.height / 2) +
         ") rotate(-90)' font-size='11' text-anchor='middle'>" + xml_escape(panel.y_label) + "</text>\n";
  return out;
}

std::string markers(const Frame& f, const Series& s) {
  std::string out;
  for (std::size_t i = 0; i < std::min(s.xs.size(), s.ys.size()); ++i) {
    out += "<circle cx='" + fmt(f.px(s.xs[i])) + "' cy='" + fmt(f.py(s.ys[i])) + "' r='3.5' fill='" + s.color + "'/>\n";
  }
  return out;
}

std::string polyline(const Frame& f, const Series& s) {
  std::string points;
  const std::size_t n = std::min(s.xs.size(), s.ys.size());
  // Thin very long series so the file stays small; the shape is kept.
  const std::size_t stride = std::max<std::size_t>(1, n / 2000);
  for (std::size_t i = 0; i < n; i += stride) points += fmt(f.px(s.xs[i])) + "," + fmt(f.py(s.ys[i])) + " ";
  if (n > 0 && (n - 1) % stride != 0) points += fmt(f.px(s.xs[n - 1])) + "," + fmt(f.py(s.ys[n - 1]));
  return "<polyline fill='none' stroke='" + s.color + "' stroke-width='1.6'" +
         (s.dashed ? " stroke-dasharray='6,4'" : "") + " points='" + points + "'/>\n";
}

std::string legend(const Frame& f, const Panel& panel) {
  std::string out;
  double x = f.left + f.width - 8;
  for (auto it = panel.series.rbegin(); it != panel.series.rend(); ++it) {
    if (it->label.empty()) continue;  // unlabelled series stay out of the legend
    const double w = 7.0 * it->label.size() + 26;
    x -= w;
    if (it->points) {
      out += "<circle cx='" + fmt(x + 8) + "' cy='" + fmt(f.top - 12) + "' r='3.5' fill='" + it->color + "'/>\n";
    } else {
      out += "<line x1='" + fmt(x) + "' y1='" + fmt(f.top - 12) + "' x2='" + fmt(x + 16) + "' y2='" + fmt(f.top - 12) +
             "' stroke='" + it->color + "' stroke-width='2'" + (it->dashed ? " stroke-dasharray='4,3'" : "") + "/>\n";
    }
    out += "<text x='" + fmt(x + 20) + "' y='" + fmt(f.top - 8) + "' font-size='11'>" + xml_escape(it->label) +
           "</text>\n";
  }
  return out;
}

}  // namespace

std::string xml_escape(const std::string& text) {
  std::string out;
  for (char c : text) {
    if (c == '<')
      out += "&lt;";
    else if (c == '>')
      out += "&gt;";
    else if (c == '&')
      out += "&amp;";
    else if (c == '\'')
      out += "&apos;";
    else if (c == '"')
      out += "&quot;";
    else
      out += c;
  }
  return out;
}

std::vector<double> nice_ticks(double lo, double hi, int target) {
  std::vector<double> ticks;
  if (!(hi > lo) || !std::isfinite(lo) || !std::isfinite(hi)) return ticks;
  const double raw = (hi - lo) / std::max(1, target);
  const double power = std::pow(10.0, std::floor(std::log10(raw)));
  double step = power;
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    step = m * power;
    if (step >= raw) break;
  }
  for (double t = std::ceil(lo / step) * step; t <= hi + 1e-9 * step; t += step) {
    ticks.push_back(std::abs(t) < 1e-12 * step ? 0.0 : t);
  }
  return ticks;
}

std::string render_panels(const std::string& title, const std::vector<Panel>& panels, int width_px,
                          int panel_height_px) {
  const double margin_left = 70, margin_right = 20, header = 40, gap = 60;
  const double height = header + panels.size() * (panel_height_px + gap);
  std::string out = "<?xml version='1.0' encoding='UTF-8'?>\n<svg xmlns='http://www.w3.org/2000/svg' width='" +
                    fmt(width_px) + "' height='" + fmt(height) + "' font-family='sans-serif'>\n";
  out += "<rect width='100%' height='100%' fill='#fafafa'/>\n";
  out +=
      "<text x='" + fmt(margin_left) + "' y='24' font-size='16' font-weight='bold'>" + xml_escape(title) + "</text>\n";
  for (std::size_t p = 0; p < panels.size(); ++p) {
    const Panel& panel = panels[p];
    Frame f{margin_left,
            header + gap * 0.5 + p * (panel_height_px + gap),
            width_px - margin_left - margin_right,
            double(panel_height_px),
            {},
            {}};
    for (const Series& s : panel.series) {
      for (double v : s.xs) f.x.include(v);
      for (double v : s.ys) f.y.include(v);
    }
    f.x.pad();
    f.y.pad();
    if (panel.equal_aspect) equalize(f);
    out += axes(f, panel);
    for (const Series& s : panel.series) out += s.points ? markers(f, s) : polyline(f, s);
    out += legend(f, panel);
  }
  return out + "</svg>\n";
}

}  // namespace flatnav::io

namespace flatnav::io {
namespace {

/// The number in attribute `name='...'` of the first tag of an SVG document (0 when absent).
double root_attribute(const std::string& document, const std::string& name) {
  const std::size_t root = document.find("<svg");
  if (root == std::string::npos) return 0.0;
  const std::size_t at = document.find(" " + name + "='", root);
  if (at == std::string::npos || at > document.find('>', root)) return 0.0;
  return std::atof(document.c_str() + at + name.size() + 3);
}

}  // namespace

std::string stack_svgs(const std::vector<std::string>& documents) {
  double width = 0.0, height = 0.0;
  std::string body;
  for (const std::string& document : documents) {
    const std::size_t root = document.find("<svg");
    if (root == std::string::npos) continue;
    // Nested <svg> elements keep their own coordinates; shift each one down.
    body += "<svg y='" + fmt(height) + "'" + document.substr(root + 4) + "\n";
    width = std::max(width, root_attribute(document, "width"));
    height += root_attribute(document, "height");
  }
  return "<?xml version='1.0' encoding='UTF-8'?>\n<svg xmlns='http://www.w3.org/2000/svg' width='" + fmt(width) +
         "' height='" + fmt(height) + "' font-family='sans-serif'>\n" + body + "</svg>\n";
}

Series limit_line(const std::string& label, const std::string& color, double t0, double t1, double value) {
  return {label, color, {t0, t1}, {value, value}, true};
}

std::string lean_and_speed_panels(const std::vector<double>& t_s, const std::vector<double>& lean_deg,
                                  const std::vector<double>& speed_mps, double lean_limit_deg, double speed_limit_mps,
                                  std::vector<Series> extra_lean) {
  const double t0 = t_s.empty() ? 0.0 : t_s.front(), t1 = t_s.empty() ? 1.0 : t_s.back();
  std::vector<Series> lean{{"lean", "#2ca02c", t_s, lean_deg}, limit_line("limit", "#d62728", t0, t1, lean_limit_deg)};
  for (Series& extra : extra_lean) lean.push_back(std::move(extra));
  return render_panels(
      "Over time", {{"Combined lean", "t (s)", "degrees", std::move(lean)},
                    {"Speed",
                     "t (s)",
                     "m/s",
                     {{"speed", "#1f77b4", t_s, speed_mps}, limit_line("limit", "#d62728", t0, t1, speed_limit_mps)}}});
}

Series histogram_series(const std::string& label, const std::string& color, const std::vector<double>& values,
                        double lo, double hi, int bins) {
  bins = std::max(1, bins);
  if (!(hi > lo)) hi = lo + 1.0;
  std::vector<double> counts(static_cast<std::size_t>(bins), 0.0);
  const double width = (hi - lo) / bins;
  for (double v : values) {
    if (!std::isfinite(v)) continue;
    counts[static_cast<std::size_t>(std::clamp(std::floor((v - lo) / width), 0.0, bins - 1.0))] += 1.0;
  }
  Series s{label, color, {lo}, {0.0}};
  for (int i = 0; i < bins; ++i) {
    s.xs.insert(s.xs.end(), {lo + i * width, lo + (i + 1) * width});
    s.ys.insert(s.ys.end(), {counts[i], counts[i]});
  }
  s.xs.push_back(hi), s.ys.push_back(0.0);
  return s;
}

}  // namespace flatnav::io
