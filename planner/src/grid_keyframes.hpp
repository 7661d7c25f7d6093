#pragma once
// The lattice planner's other keyframe source: the footprint's grid path, searched on the fine
// footprint grid toward the goal with the coarse goal distance as guide, cut to its turning points
// by line-of-sight shortcuts that keep its clearance, and built into one checked chain like the
// lattice's keyframes. Internal to the planner library.

#include "flatnav/maps/footprint_grid.hpp"
#include "flatnav/planner/lattice_planner.hpp"
#include "flatnav/planner/trajectory_builder.hpp"

namespace flatnav {

/// Keyframes from the footprint's grid path: its turning points, joined by rest-to-rest moves as the
/// fallback, smoothed into one chain like the lattice's. `distance` is the coarse distance to the
/// goal; `from_start` is the fine grid's search, restarted here. Sets result.keyframes_m (result.limits
/// are the limits the chain keeps). kBudgetExhausted when the deadline passes first.
[[nodiscard]] TrajectoryBuild build_from_grid(const FlatConstants& k, const PlanningMap& map, const PlanarState& start,
                                              const PlanGoal& goal, GoalDistance& distance, GoalDistance& from_start,
                                              const PlannerOptions& options, const Deadline& deadline,
                                              PlanResult& result);

}  // namespace flatnav
