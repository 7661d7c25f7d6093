#include "flatnav/io/pictures.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "flatnav/io/map_view.hpp"
#include "flatnav/io/svg_plot.hpp"
#include "flatnav/primitives/trajectory_sampling.hpp"

namespace flatnav::io {
namespace {

constexpr double kDegPerRad = 180.0 / M_PI;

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
  return stack_svgs(
      {map, lean_and_speed_panels(t, lean, path.values, plan.limits.normal.lean_limit_rad * kDegPerRad,
                                      plan.limits.normal.speed_limit_mps)});
}

}  // namespace flatnav::io
