#include "grid_keyframes.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "flatnav/maps/collision.hpp"

namespace flatnav {
namespace {

/// The grid path's vertices where it turns: from each, the farthest later cell in straight view
/// (and within max_m), as line-of-sight shortcuts do. A shortcut keeps the clearance the grid path
/// kept where it replaces it, less 0.1 m (up to the footprint plus margin_m: the clearance cost's
/// centred path is not pulled back against a wall), and always the footprint plus 2 cm, or what its
/// ends have where they have less (so a line may leave a tight spot).
std::vector<std::array<double, 2>> shortcut(const ClearanceField& field, double radius,
                                            const std::vector<std::array<double, 2>>& path, double max_m,
                                            double margin_m, const Deadline& deadline) {
  constexpr double kMargin_m = 0.02;
  constexpr double kGive_m = 0.1;  // a shortcut may pass this much nearer than the path did: fewer, straighter lines
  const double keep = radius + std::max(kMargin_m, margin_m);
  std::vector<double> clearance(path.size());
  for (std::size_t k = 0; k < path.size(); ++k) {
    if (k % 64 == 63 && deadline.passed()) return {};
    clearance[k] = field.clearance_m(path[k][0], path[k][1], keep + field.resolution_m());
  }
  std::vector<std::array<double, 2>> out{path.front()};
  for (std::size_t i = 0; i + 1 < path.size();) {
    if (deadline.passed()) return {};
    std::size_t j = i + 1;
    double least_on_path = std::min(clearance[i], clearance[j]);
    for (; j + 1 < path.size(); ++j) {
      if (std::hypot(path[j + 1][0] - path[i][0], path[j + 1][1] - path[i][1]) > max_m) break;
      const double least = std::min(least_on_path, clearance[j + 1]);
      const double need =
          std::max(std::min({radius + kMargin_m, clearance[i], clearance[j + 1]}), std::min(keep, least) - kGive_m);
      if (!line_keeps_clearance(field, path[i], path[j + 1], need)) break;
      least_on_path = least;
    }
    out.push_back(path[j]);
    i = j;
  }
  return out;
}

}  // namespace

TrajectoryBuild build_from_grid(const FlatConstants& k, const PlanningMap& map, const PlanarState& start,
                                const PlanGoal& goal, GoalDistance& distance, GoalDistance& from_start,
                                const PlannerOptions& options, const Deadline& deadline, PlanResult& result) {
  constexpr double kMaxKeyframeSpacing_m = 3.0;
  // The fine grid's path, searched from the start toward the goal with the coarse distance as guide.
  // With the lattice's clearance cost when asked, so the path keeps off walls where there is room.
  const PlanningObjective& objective = options.objective;
  // Without the cost, weighted A*: the path is a guide that the shortcuts straighten, and within a
  // fifth of the shortest it settles about half the cells where the coarse guide is optimistic about
  // a passage. The costed path (the closed loop's) stays the cheapest: it is what keeps off walls.
  constexpr double kPlainPathHeuristicWeight = 1.2;
  const ClearanceCost cost{objective.grid_clearance_cost ? &map.field() : nullptr, objective.clearance_margin_m,
                           objective.clearance_weight, objective.grid_clearance_cost ? 1.0 : kPlainPathHeuristicWeight};
  from_start.restart({start.x.x_m, start.y.x_m}, goal.position_m, &distance, cost, deadline);
  std::vector<std::array<double, 2>> path = from_start.path_from(goal.position_m[0], goal.position_m[1]);
  TrajectoryBuild none;
  if (deadline.passed()) none.status = PlanStatus::kBudgetExhausted;
  if (path.empty() || deadline.passed()) return none;
  std::reverse(path.begin(), path.end());
  path.push_back(goal.position_m);
  const double radius = map.footprint_radius_m();
  const std::vector<std::array<double, 2>> vertices =
      shortcut(map.field(), radius, path, kMaxKeyframeSpacing_m,
               objective.grid_clearance_cost ? objective.clearance_margin_m : 0.0, deadline);
  if (deadline.passed()) {
    none.status = PlanStatus::kBudgetExhausted;
    return none;
  }
  result.keyframes_m = vertices;
  TrajectoryBuildRequest request;
  request.start = start;
  request.goal_m = goal.position_m, request.goal_velocity_mps = goal.velocity_mps;
  request.limits = result.limits;
  request.fallback = rest_to_rest_chain(k, request.limits, start, vertices, goal.velocity_mps, &map, deadline);
  if (deadline.passed()) {
    none.status = PlanStatus::kBudgetExhausted;
    return none;
  }
  request.smooth = options.smooth;
  request.deadline = deadline;
  request.braking_decel_mps2 = options.objective.braking_decel_mps2;
  request.timing_tolerance = options.timing_tolerance;
  request.timing_method = options.timing_method;
  request.keyframe_spacing_m = options.keyframe_spacing_m;
  request.ramp_keyframes = options.ramp_keyframes;
  request.pull_waypoints = options.pull_waypoints;
  // Where the smooth chain must be held to the path, it passes a turning point slowly along the
  // path's mean direction there, not at rest.
  constexpr double kPinSpeed_mps = 0.3;
  for (std::size_t i = 1; i + 1 < vertices.size(); ++i) {
    const double ax = vertices[i][0] - vertices[i - 1][0], ay = vertices[i][1] - vertices[i - 1][1];
    const double bx = vertices[i + 1][0] - vertices[i][0], by = vertices[i + 1][1] - vertices[i][1];
    const double la = std::hypot(ax, ay), lb = std::hypot(bx, by);
    const double dx = (la > 0 ? ax / la : 0) + (lb > 0 ? bx / lb : 0),
                 dy = (la > 0 ? ay / la : 0) + (lb > 0 ? by / lb : 0);
    const double norm = std::hypot(dx, dy);  // 2 cos(turn / 2): slower into sharper turns
    const std::array<double, 2> pin = norm > 1e-6
                                          ? std::array<double, 2>{0.5 * kPinSpeed_mps * dx, 0.5 * kPinSpeed_mps * dy}
                                          : std::array<double, 2>{0.0, 0.0};
    request.waypoints.push_back({vertices[i], pin});
  }
  return build_trajectory(k, map, request);
}

}  // namespace flatnav
