#include "flatnav/io/trip_svg.hpp"

#include <algorithm>
#include <cmath>

#include "flatnav/io/map_view.hpp"
#include "flatnav/io/svg_plot.hpp"
#include "flatnav/primitives/trajectory_sampling.hpp"

namespace flatnav::io {
namespace {

constexpr double kDegPerRad = 180.0 / M_PI;

}  // namespace

std::string trip_svg(const std::string& title, const TripRecord& trip) {
  MapPath planned = MapPath::line("first plan", "#777777");
  if (!trip.events.empty() && trip.events.front().plan) {
    for (const auto& s : sample_trajectory(trip.constants, *trip.events.front().plan, 0.05))
      planned.xs.push_back(s.x.x_m), planned.ys.push_back(s.y.x_m);
  }
  MapPath executed = MapPath::line("executed", "#1f77b4");
  executed.value_label = "speed (m/s)";
  executed.value_max = trip.limits.normal.speed_limit_mps;
  executed.width_px = 3.0;
  MapPath push_marks = MapPath::line("pushes", "#d62728"), replan_marks = MapPath::line("re-plans", "#000000");
  push_marks.points = replan_marks.points = true;
  push_marks.point_radius_px = 6.0;
  replan_marks.point_radius_px = 3.0;
  std::vector<double> t, lean, planned_lean, push_t, push_lean, saturated_t, saturated_lean;
  std::size_t next_push = 0;
  std::vector<Push> sorted = trip.pushes;
  std::sort(sorted.begin(), sorted.end(), [](const Push& a, const Push& b) { return a.t_s < b.t_s; });
  for (const LogRow& row : *trip.log) {
    const double v = std::hypot(row.x.v_mps, row.y.v_mps), l = std::hypot(row.x.lean_rad, row.y.lean_rad) * kDegPerRad;
    executed.xs.push_back(row.x.x_m), executed.ys.push_back(row.y.x_m), executed.values.push_back(v);
    t.push_back(row.t_s), lean.push_back(l);
    planned_lean.push_back(std::hypot(row.ref_lean_x_rad, row.ref_lean_y_rad) * kDegPerRad);
    if (row.lean_saturated) saturated_t.push_back(row.t_s), saturated_lean.push_back(l);
    for (; next_push < sorted.size() && sorted[next_push].t_s <= row.t_s; ++next_push) {
      push_marks.xs.push_back(row.x.x_m), push_marks.ys.push_back(row.y.x_m);
      push_t.push_back(row.t_s), push_lean.push_back(l);
    }
  }
  for (std::size_t i = 1; i < trip.events.size(); ++i)
    replan_marks.xs.push_back(trip.events[i].position_m[0]), replan_marks.ys.push_back(trip.events[i].position_m[1]);
  const std::string map = map_svg(title + ": " + trip.verdict, *trip.grid, *trip.field, trip.footprint_radius_m,
                                  {planned, executed, replan_marks, push_marks});
  Series push_series{"push", "#d62728", push_t, push_lean};
  push_series.points = true;
  Series planned_series{"planned lean", "#555555", t, planned_lean};
  planned_series.dashed = true;
  Series saturated_series{"lean command saturated", "#9467bd", saturated_t, saturated_lean};
  saturated_series.points = true;
  const double t0 = t.empty() ? 0.0 : t.front(), t1 = t.empty() ? 1.0 : t.back();
  const std::string panels = lean_and_speed_panels(
      t, lean, executed.values, trip.limits.normal.lean_limit_rad * kDegPerRad, trip.limits.normal.speed_limit_mps,
      {planned_series, limit_line("emergency limit", "#ff9896", t0, t1, trip.limits.emergency_lean_rad * kDegPerRad),
       push_series, saturated_series});
  return stack_svgs({map, panels});
}

}  // namespace flatnav::io
