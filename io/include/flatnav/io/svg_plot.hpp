#pragma once
// Small SVG charts for reports: stacked time-series panels and an x-y path
// panel, with axes, ticks, legends and limit lines. Pure text generation.

#include <string>
#include <vector>

namespace flatnav::io {

/// Text made safe inside SVG/XML elements and single- or double-quoted attributes.
[[nodiscard]] std::string xml_escape(const std::string& text);

struct Series {
  std::string label;
  std::string color;  ///< Any SVG colour.
  std::vector<double> xs;
  std::vector<double> ys;
  bool dashed = false;
  bool points = false;  ///< Draw markers at the points instead of a line.
};

struct Panel {
  std::string title;
  std::string x_label;
  std::string y_label;
  std::vector<Series> series;
  bool equal_aspect = false;  ///< For maps and paths: one metre is as long on both axes.
};

/// One SVG document with the panels stacked vertically, each `panel_height_px` tall.
[[nodiscard]] std::string render_panels(const std::string& title, const std::vector<Panel>& panels, int width_px = 900,
                                        int panel_height_px = 230);

/// The panels under a plan or a trip: the combined lean and the speed over time, each against its
/// limit (dashed); `extra_lean` (e.g. an emergency limit, push markers) is drawn on the lean panel.
[[nodiscard]] std::string lean_and_speed_panels(const std::vector<double>& t_s, const std::vector<double>& lean_deg,
                                                const std::vector<double>& speed_mps, double lean_limit_deg,
                                                double speed_limit_mps, std::vector<Series> extra_lean = {});

/// A dashed horizontal line at `value` from t0 to t1.
[[nodiscard]] Series limit_line(const std::string& label, const std::string& color, double t0, double t1, double value);

/// A histogram of `values` in `bins` equal bins over [lo, hi] as a step outline (x: the value, y: how
/// many), for a panel of render_panels; values outside the range count in the end bins, so that
/// none goes missing. Outlines of several series overlay legibly where filled bars would hide each other.
[[nodiscard]] Series histogram_series(const std::string& label, const std::string& color,
                                      const std::vector<double>& values, double lo, double hi, int bins = 30);

/// SVG documents one below the other in one document (each keeps its own size; the widest sets the width).
[[nodiscard]] std::string stack_svgs(const std::vector<std::string>& documents);

/// Tick positions for [lo, hi]: 1, 2 or 5 times a power of ten, about `target` of them.
[[nodiscard]] std::vector<double> nice_ticks(double lo, double hi, int target = 6);

}  // namespace flatnav::io
