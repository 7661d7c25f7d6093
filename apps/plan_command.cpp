#include "plan_command.hpp"

#include <cmath>
#include <ostream>

#include "common.hpp"
#include "flatnav/maps/io/map_readers.hpp"
#include "flatnav/planner/lattice_planner.hpp"
#include "flatnav/primitives/io/input_error.hpp"
#include "flatnav/primitives/io/primitive_library_yaml.hpp"
#include "flatnav/primitives/io/trajectory_csv.hpp"
#include "json_line.hpp"
#include "map_command.hpp"
#include "map_view.hpp"

namespace flatnav::apps {

int run_plan(const PlanOptions& options, std::ostream& out, std::ostream& err) {
  if (options.planner != "lattice") {
    throw InputError("--planner", "only 'lattice' is available in this version, not '" + options.planner + "'");
  }
  require_positive("--time-budget-ms", options.time_budget_ms);
  if (!(options.heuristic_weight >= 1.0) || !std::isfinite(options.heuristic_weight)) {
    throw InputError("--weight", "must be a finite number >= 1");
  }
  const RobotModel robot = load_robot(options.robot_path);
  const FlatConstants k = flat_constants(robot);
  const auto [sx, sy] = parse_pair(options.start, "--start");
  const auto [gx, gy] = parse_pair(options.goal, "--goal");
  const OccupancyGrid grid = load_map(options.map_path, robot, {});
  const PrimitiveLibrary library = options.primitives_path.empty()
                                       ? generate_library(k, default_lattice(robot))
                                       : read_library_yaml(options.primitives_path).library;
  const ClearanceField field(grid);
  PlannerOptions planner;
  planner.time_budget_ms = options.time_budget_ms;
  planner.heuristic_weight = options.heuristic_weight;
  const PlanResult plan =
      plan_on_lattice(k, robot, field, library, {sx, 0.0, 0.0, 0.0, 0.0}, {sy, 0.0, 0.0, 0.0, 0.0}, {gx, gy}, planner);
  JsonLine json;
  json.add("status", std::string(plan.status == PlanStatus::kOk ? "ok" : "no_path"))
      .add("planning_time_ms", plan.planning_time_ms)
      .add("expansions", plan.expansions);
  if (plan.status != PlanStatus::kOk) {
    json.add("reason", std::string(to_string(plan.status)));
    out << json.str() << "\n";
    err << "flatnav plan: no path: " << to_string(plan.status) << "\n";
    return 1;
  }
  const auto samples = sample_trajectory(k, plan.chain, 1.0 / robot.control_rate_hz);
  double length = 0.0, max_lean = 0.0;
  for (std::size_t i = 1; i < samples.size(); ++i) {
    length += std::hypot(samples[i].x.x_m - samples[i - 1].x.x_m, samples[i].y.x_m - samples[i - 1].y.x_m);
  }
  for (const auto& s : samples) max_lean = std::max(max_lean, std::hypot(s.x.lean_rad, s.y.lean_rad));
  std::string svg;
  if (!options.svg_path.empty()) {
    MapPath keyframes{"lattice keyframes", "#999999", {}, {}}, path{"plan", "#1f77b4", {}, {}};
    for (const auto& p : plan.keyframes_m) keyframes.xs.push_back(p[0]), keyframes.ys.push_back(p[1]);
    for (const auto& s : samples) path.xs.push_back(s.x.x_m), path.ys.push_back(s.y.x_m);
    svg = map_svg("flatnav plan on " + options.map_path, grid, field, robot.footprint_radius_m, {keyframes, path});
  }
  write_trajectory_csv(options.out_path, samples);
  if (!options.svg_path.empty()) write_file_atomically(options.svg_path, svg);
  json.add("duration_s", plan.chain.duration_s())
      .add("length_m", length)
      .add("max_lean_deg", max_lean * 180.0 / M_PI)
      .add("min_clearance_m", plan.min_clearance_m)
      .add("smoothed", plan.smoothed);
  out << json.str() << "\n";
  return 0;
}

}  // namespace flatnav::apps
