#pragma once
// The lattice planner: from a measured start state to a goal at rest, a
// collision-free C4 trajectory that keeps the combined lean and the speed
// within the robot's limits.

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "flatnav/planner/plan_result.hpp"
#include "flatnav/planner/planning_map.hpp"
#include "flatnav/planner/planning_problem.hpp"
#include "flatnav/planner/trajectory_builder.hpp"
#include "flatnav/primitives/auto_timing.hpp"
#include "flatnav/primitives/lattice.hpp"

namespace flatnav {

/// What the search minimizes besides time (as OMPL's OptimizationObjective): the cost of a primitive.
struct PlanningObjective {
  /// Smoothness cost: each primitive also costs weight x |v_end - v_start| / (g tan(lean limit)), the
  /// time a lean-limited acceleration takes for its change of velocity (turns and speed changes cost,
  /// zig-zags most). Costs stay >= durations, so the heuristic stays admissible.
  double smoothness_weight = 0.1;
  /// Clearance cost, like Nav2's inflation: a primitive whose footprint clearance c falls below the
  /// margin costs duration x (1 + weight x (margin - c) / margin): plans keep off walls where there
  /// is room (a push near a wall has room to be absorbed), and still pass where there is not.
  double clearance_margin_m = 0.3;
  double clearance_weight = 1.0;
  /// When > 0, a primitive at speed v (the larger end speed) must clear obstacles by its braking
  /// distance v^2 / (2 a): narrow passages are taken slowly (a push at speed needs room to stop).
  double braking_decel_mps2 = 0.0;
  /// The grid path (where the lattice cannot pass in time) keeps off walls by the same clearance
  /// cost, and its shortcuts keep what it kept: a push beside a shelf has room to be stopped. Off,
  /// the grid path hugs walls and is found faster.
  bool grid_clearance_cost = false;
};

struct PlannerOptions {
  double heuristic_weight = 2.0;  ///< Weighted A*: cost <= weight x optimal + goal_slack_s (on the lattice).
  /// A weighted A* search that has not reached the goal after flood_expansions expansions goes on at
  /// flood_weight (when larger): most queries end well before and keep heuristic_weight's plans, and
  /// the rare one that floods (aisles the clearance cost makes dear, a door few primitives thread)
  /// ends soon, with a plan a few per cent slower. 0 expansions: from the start.
  long flood_expansions = 300;
  double flood_weight = 3.0;
  /// The search ends once no open state promises a plan more than this much cheaper (cost in s) than
  /// the goal already found. Near a goal at rest, states still moving look cheaper than they are (the
  /// heuristic knows nothing of braking): 0 expands them all first. The chain is re-timed afterwards,
  /// so a second of lattice cost changes little.
  /// ARA* (anytime) does not use it: it spends its budget improving the plan.
  double goal_slack_s = 1.0;
  /// The heuristic carries the clearance cost (a lower bound of it on the coarse grid): the search
  /// knows a goal among obstacles costs more to reach and floods less around it.
  bool clearance_aware_heuristic = true;
  /// ARA*: a first solution with heuristic_weight, then the weight is lowered by weight_step (reusing
  /// the search so far) and the plan improved until the weight reaches 1 or the time budget is spent.
  bool anytime = false;
  double weight_step = 0.5;
  /// ARA* improves its plan for this share of the budget; the rest is the smoothing's.
  double anytime_search_share = 0.8;
  /// The lattice search may use this share of the budget; if it has not reached the goal by then (or
  /// stalls, below), the keyframes come from the footprint's grid path instead.
  double lattice_budget_share = 0.5;
  /// The lattice search stalls when this many expansions bring it no nearer the goal (by the
  /// heuristic): it is flooding a place its primitives cannot leave the way the grid path does.
  long stall_expansions = 1000;
  bool grid_fallback = true;      ///< Fall back to the grid path (else report the search's failure).
  double goal_tolerance_m = 0.3;  ///< Lattice states this close to the goal may end the search (then a
                                  ///< regenerated segment reaches the exact goal); for a moving goal at
                                  ///< least its speed x 1 s, from lattice velocities within 0.35 m/s of its own.
  bool smooth = true;             ///< Re-time the keyframes as one chain (else: the primitives as they are).
  /// The chain timing optimizer's tolerance (AutoTimingOptions::relative_tolerance), a per cent: the
  /// SQP's later steps change the total duration by less, and cost much of a query. With the
  /// penalty method, the segments still slower than their limits require are then shortened
  /// (AutoTimingOptions::shorten_to_limits). The closed loop asks for a tighter tolerance
  /// (closed_loop_planner_options): its chains carry braking speed caps.
  double timing_tolerance = 1e-2;
  /// The chain timing's method (AutoTimingOptions::method).
  TimingMethod timing_method = TimingMethod::kSequentialQp;
  /// Keyframe intervals longer than this (m) with room around them are divided for the chain
  /// (TrajectoryBuildRequest::keyframe_spacing_m). 0: no division and no pulled waypoints.
  double keyframe_spacing_m = kDefaultKeyframeSpacing_m;
  bool ramp_keyframes = true;  ///< TrajectoryBuildRequest::ramp_keyframes: brisk starts and stops.
  bool pull_waypoints = true;  ///< TrajectoryBuildRequest::pull_waypoints: straight lines past the lattice's zig-zag.
  bool record_reach = false;   ///< Keep the positions of the expanded states (for pictures).
  PlanningObjective objective;
};

namespace detail {
struct LibraryTables;
}  // namespace detail

/// What the lattice search needs of a library alone (its lattice velocities, the primitives leaving
/// each, their steps and their paths prepared for collision checks). Building it takes milliseconds,
/// so planners of one library on several maps (a map that changes as a sensor sees obstacles) share one.
using LibraryTablesPtr = std::shared_ptr<const detail::LibraryTables>;
[[nodiscard]] LibraryTablesPtr build_library_tables(const FlatConstants& k, const PrimitiveLibrary& library);

/// The lattice planner of one map and library, for query after query (as an OMPL Planner holds its
/// SpaceInformation): the per-primitive tables are computed when it is constructed, the search keeps
/// its memory, and the heuristic's goal distance stays from one query to the next to the same goal,
/// so a re-plan reuses every distance settled so far (they are exact whatever start focused them).
/// The map and the library must outlive it. Not thread-safe: one per thread.
class LatticePlanner {
 public:
  /// Builds the tables and allocates the search's workspaces, prefaulted (about 12 bytes a map cell,
  /// zeroed here), so that no query takes a page fault in them, and
  /// computes the heuristic's clearance cost on every coarse cell for queries with `typical`'s
  /// objective (others compute theirs as they go, and keep it). `tables`, when given, must have been
  /// built for this k and library (build_library_tables); null: they are built here.
  LatticePlanner(const FlatConstants& k, const PlanningMap& map, const PrimitiveLibrary& library,
                 const PlannerOptions& typical = {}, LibraryTablesPtr tables = nullptr);
  /// For a planner that answers one query (plan_on_lattice): workspace pages are faulted in as used.
  struct OneQuery {};
  LatticePlanner(const FlatConstants& k, const PlanningMap& map, const PrimitiveLibrary& library, OneQuery);
  ~LatticePlanner();
  LatticePlanner(LatticePlanner&&) noexcept;
  LatticePlanner& operator=(LatticePlanner&&) noexcept;

  /// Plans from problem.start to problem.goal. The footprint is the map's, the lean and speed limits
  /// the library's lattice (within problem.limits). A goal velocity is rounded to the nearest lattice
  /// velocity for the search; the last segment reaches the exact goal state. Keyframes come from the
  /// lattice search or, where it cannot thread a passage within its share of the budget, from the
  /// footprint's grid path (PlanResult::source); either way they become one checked chain. A start
  /// equal to a goal at rest is a plan that stays. A start past the limits, with problem.limits
  /// giving an emergency limit above the normal one, first brakes back within them by a map-checked
  /// stop (PlanResult::braking_s). kInvalidProblem when problem.validate() fails.
  [[nodiscard]] PlanResult plan(const PlanningProblem& problem, const PlannerOptions& options = {});
  [[nodiscard]] const PlanningMap& map() const;
  [[nodiscard]] const PrimitiveLibrary& library() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// One query on a planner built for it (workspace pages faulted in as they are used): as
/// LatticePlanner::plan.
[[nodiscard]] PlanResult plan_on_lattice(const FlatConstants& k, const PlanningMap& map,
                                         const PrimitiveLibrary& library, const PlanningProblem& problem,
                                         const PlannerOptions& options = {});

}  // namespace flatnav
