#include "flatnav/io/pictures.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "flatnav/io/map_view.hpp"
#include "flatnav/io/svg_plot.hpp"
#include "flatnav/primitives/trajectory_sampling.hpp"

namespace flatnav::io {
namespace {

constexpr double kDegPerRad = 180.0 / M_PI;

const char* controller_colour(const std::string& controller) {
  static const std::map<std::string, const char*> colours{
      {"cascaded", "#1f77b4"}, {"lqr", "#2ca02c"}, {"inverse-dynamics", "#ff7f0e"}, {"feedforward", "#9467bd"}};
  const auto it = colours.find(controller);
  return it == colours.end() ? "#444444" : it->second;
}

/// One histogram panel: the same bins for every controller.
Panel histogram_panel(const std::string& title, const std::string& x_label,
                      const std::vector<std::vector<double>>& per_controller, const std::vector<std::string>& names,
                      const std::string& y_label = "trips") {
  double lo = 0.0, hi = 0.0;
  for (const auto& v : per_controller) {
    for (double x : v) lo = std::min(lo, x), hi = std::max(hi, x);
  }
  Panel panel{title, x_label, y_label, {}};
  for (std::size_t c = 0; c < names.size(); ++c) {
    panel.series.push_back(
        histogram_series(names[c], controller_colour(names[c]), per_controller[c], lo, hi > lo ? hi : lo + 1.0, 40));
  }
  return panel;
}

/// A dashed vertical line at x over the panel's histograms: the limit a reader judges them against.
void add_limit(Panel& panel, const std::string& label, double x) {
  double top = 1.0;
  for (const Series& s : panel.series) {
    for (double y : s.ys) top = std::max(top, y);
  }
  Series line{label, "#d62728", {x, x}, {0.0, top}};
  line.dashed = true;
  panel.series.push_back(line);
}

/// "0.25 deg": a limit's label.
std::string format_limit(double value, const char* unit) {
  char text[64];
  std::snprintf(text, sizeof text, "%g %s", value, unit);
  return text;
}

}  // namespace

std::string trajectory_svg(const std::vector<TrajectorySample>& samples, const std::vector<Keyframe>& keyframes,
                           double lean_limit_rad) {
  std::vector<double> t, x, y, vx, vy, lx, ly, lean, limit, speed, key_x, key_y;
  for (const Keyframe& kf : keyframes) {
    if (kf.axes[0].x_m && kf.axes[1].x_m) key_x.push_back(*kf.axes[0].x_m), key_y.push_back(*kf.axes[1].x_m);
  }
  for (const TrajectorySample& s : samples) {
    t.push_back(s.t_s);
    x.push_back(s.x.x_m);
    y.push_back(s.y.x_m);
    vx.push_back(s.x.v_mps);
    vy.push_back(s.y.v_mps);
    speed.push_back(std::hypot(s.x.v_mps, s.y.v_mps));
    lx.push_back(s.x.lean_rad * kDegPerRad);
    ly.push_back(s.y.lean_rad * kDegPerRad);
    lean.push_back(std::hypot(s.x.lean_rad, s.y.lean_rad) * kDegPerRad);
    limit.push_back(lean_limit_rad * kDegPerRad);
  }
  const std::vector<Panel> panels = {
      {"Ball path seen from above",
       "x (m)",
       "y (m)",
       {{"ball contact point", "#1f77b4", x, y}, {"keyframes", "#d62728", key_x, key_y, false, true}},
       true},
      {"Position", "t (s)", "m", {{"x", "#1f77b4", t, x}, {"y", "#ff7f0e", t, y}}},
      {"Velocity",
       "t (s)",
       "m/s",
       {{"vx", "#1f77b4", t, vx}, {"vy", "#ff7f0e", t, vy}, {"speed", "#2ca02c", t, speed}}},
      {"Lean",
       "t (s)",
       "degrees",
       {{"lean x", "#1f77b4", t, lx},
        {"lean y", "#ff7f0e", t, ly},
        {"combined", "#2ca02c", t, lean},
        {"limit", "#d62728", t, limit, true}}},
  };
  return render_panels("flatnav trajectory", panels);
}

std::string simulation_svg(const std::vector<TrajectorySample>& plan, const SimulationResult& result,
                           const Limits& limits) {
  std::vector<double> pt, px, py, t, x, y, rx, ry, lean, tx, ty;
  for (const TrajectorySample& s : plan) pt.push_back(s.t_s), px.push_back(s.x.x_m), py.push_back(s.y.x_m);
  for (const LogRow& row : result.log) {
    t.push_back(row.t_s);
    x.push_back(row.x.x_m);
    y.push_back(row.y.x_m);
    rx.push_back(row.ref_x_m);
    ry.push_back(row.ref_y_m);
    lean.push_back(std::hypot(row.x.lean_rad, row.y.lean_rad) * kDegPerRad);
    tx.push_back(row.torque_x_nm);
    ty.push_back(row.torque_y_nm);
  }
  const std::vector<Panel> panels = {
      {"Path seen from above",
       "x (m)",
       "y (m)",
       {{"plan", "#999999", px, py, true}, {"reference tracked", "#ff7f0e", rx, ry}, {"executed", "#1f77b4", x, y}},
       true},
      {"Position",
       "t (s)",
       "m",
       {{"x ref", "#ff7f0e", t, rx, true},
        {"x", "#1f77b4", t, x},
        {"y ref", "#d62728", t, ry, true},
        {"y", "#2ca02c", t, y}}},
      {"Combined lean",
       "t (s)",
       "degrees",
       {{"lean", "#2ca02c", t, lean},
        limit_line("limit", "#d62728", t.empty() ? 0.0 : t.front(), t.empty() ? 1.0 : t.back(),
                   limits.normal.lean_limit_rad * kDegPerRad)}},
      {"Drive torque", "t (s)", "N m", {{"tau x", "#1f77b4", t, tx}, {"tau y", "#ff7f0e", t, ty}}},
  };
  return render_panels(result.fell ? "flatnav simulate: the robot fell" : "flatnav simulate", panels);
}

std::string library_svg(const FlatConstants& k, const PrimitiveLibrary& library) {
  const auto velocities = lattice_velocities(library.lattice);
  std::vector<Panel> panels;
  const char* colours[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f"};
  for (std::size_t speed = 0; speed < library.lattice.speeds_mps.size(); ++speed) {
    const auto start = velocities[speed == 0 ? 0 : 1 + (speed - 1) * library.lattice.directions];
    Panel panel{"From " + std::to_string(library.lattice.speeds_mps[speed]).substr(0, 4) + " m/s along +x",
                "x (m)",
                "y (m)",
                {},
                true};
    int drawn = 0;
    for (const Primitive& p : library.primitives) {
      if (p.start_velocity_mps != start) continue;
      Series s{drawn == 0 ? "primitives" : "", colours[drawn % 8], {}, {}};
      for (int i = 0; i <= 40; ++i) {
        const double t = p.duration_s * i / 40.0;
        s.xs.push_back(from_flat(k, p.segment.x.jet(t)).x_m);
        s.ys.push_back(from_flat(k, p.segment.y.jet(t)).x_m);
      }
      panel.series.push_back(std::move(s));
      ++drawn;
    }
    if (drawn > 0) panels.push_back(std::move(panel));
  }
  return render_panels("flatnav primitives (" + std::to_string(library.primitives.size()) + ")", panels, 900, 420);
}

std::string plan_svg(const std::string& title, const PlanPicture& plan) {
  const auto samples = sample_trajectory(plan.constants, *plan.chain, 0.02);
  MapPath reach = MapPath::line("search reach", "#9467bd");
  reach.points = true;
  for (const auto& p : *plan.reach_m) reach.xs.push_back(p[0]), reach.ys.push_back(p[1]);
  MapPath keyframes = MapPath::line("keyframes", "#333333");
  keyframes.points = true;
  keyframes.point_radius_px = 2.5;
  for (const auto& p : *plan.keyframes_m) keyframes.xs.push_back(p[0]), keyframes.ys.push_back(p[1]);
  MapPath path = MapPath::line("plan", "#1f77b4");
  path.value_label = "speed (m/s)";
  path.value_max = plan.limits.normal.speed_limit_mps;
  path.width_px = 3.0;
  std::vector<double> t, lean;
  for (const auto& s : samples) {
    path.xs.push_back(s.x.x_m), path.ys.push_back(s.y.x_m);
    path.values.push_back(std::hypot(s.x.v_mps, s.y.v_mps));
    t.push_back(s.t_s);
    lean.push_back(std::hypot(s.x.lean_rad, s.y.lean_rad) * kDegPerRad);
  }
  const std::string map = map_svg(title, *plan.grid, *plan.field, plan.footprint_radius_m, {reach, keyframes, path});
  return stack_svgs({map, lean_and_speed_panels(t, lean, path.values, plan.limits.normal.lean_limit_rad * kDegPerRad,
                                                plan.limits.normal.speed_limit_mps)});
}

std::string campaign_svg(const CampaignPicture& c) {
  const std::vector<std::string>& names = c.controllers;
  Panel over_panel =
      histogram_panel("executed minus planned lean, unpushed trips (max per trip)", "deg", c.lean_over_plan_deg, names);
  add_limit(over_panel, format_limit(c.lean_over_plan_limit_deg, "deg"), c.lean_over_plan_limit_deg);
  Panel track_panel = histogram_panel("tracking error, unpushed trips (max per trip)", "cm", c.tracking_cm, names);
  add_limit(track_panel, "target " + format_limit(c.tracking_target_cm, "cm"), c.tracking_target_cm);
  Panel pushed_panel = histogram_panel("executed lean, pushed trips (max per trip)", "deg", c.pushed_lean_deg, names);
  add_limit(pushed_panel, "emergency limit", c.emergency_lean_deg);
  return render_panels(c.title,
                       {over_panel, track_panel, pushed_panel,
                        histogram_panel("re-plan wall time (every re-plan)", "ms", c.replan_ms, names, "re-plans"),
                        histogram_panel("trip duration", "s", c.duration_s, names)});
}

std::string simulation_map_svg(const std::string& title, const OccupancyGrid& grid, const ClearanceField& field,
                               double footprint_radius_m, const std::vector<TrajectorySample>& plan,
                               const SimulationResult& result) {
  MapPath planned = MapPath::line("plan", "#888888");
  MapPath executed = MapPath::line("executed", "#1f77b4");
  for (const TrajectorySample& s : plan) planned.xs.push_back(s.x.x_m), planned.ys.push_back(s.y.x_m);
  for (const LogRow& row : result.log) executed.xs.push_back(row.x.x_m), executed.ys.push_back(row.y.x_m);
  return map_svg(title, grid, field, footprint_radius_m, {planned, executed});
}

std::string stop_svg(const std::vector<TrajectorySample>& samples) {
  std::vector<double> t, sx, sy, lean;
  for (const auto& s : samples) {
    t.push_back(s.t_s), sx.push_back(s.x.x_m), sy.push_back(s.y.x_m);
    lean.push_back(std::hypot(s.x.lean_rad, s.y.lean_rad) * kDegPerRad);
  }
  return render_panels("flatnav recover",
                       {{"Stopping path seen from above", "x (m)", "y (m)", {{"ball", "#1f77b4", sx, sy}}, true},
                        {"Combined lean", "t (s)", "degrees", {{"lean", "#2ca02c", t, lean}}}});
}

}  // namespace flatnav::io
