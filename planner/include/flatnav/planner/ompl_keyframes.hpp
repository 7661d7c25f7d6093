#pragma once
// OMPL's geometric planners (RRT-Connect, BIT*, PRM*) as a source of keyframes:
// the planner finds a collision-free polyline for the footprint in the plane;
// its vertices become the keyframes of the same chain smoothing as the
// lattice's, with a rest-to-rest chain along the polyline as the fallback. No
// dynamics in the search: fast in clutter, but the plan is slower than the
// lattice's. This header does not include OMPL (ompl_planner.hpp does).

#include <optional>
#include <string>

#include "flatnav/planner/plan_result.hpp"
#include "flatnav/planner/planning_map.hpp"
#include "flatnav/planner/trajectory_builder.hpp"

namespace flatnav {

enum class OmplKeyframeSource { kRrtConnect, kBitStar, kPrmStar };

/// "rrtconnect", "bitstar", "prmstar" (as in `--planner ompl-...`); nullopt for anything else.
[[nodiscard]] std::optional<OmplKeyframeSource> parse_ompl_source(const std::string& name);

struct OmplPlanOptions {
  OmplKeyframeSource source = OmplKeyframeSource::kRrtConnect;
  double time_budget_ms = 1000.0;  ///< For the OMPL solve (BIT* and PRM* use all of it to improve).
  bool smooth = true;
  bool record_reach = false;  ///< Keep the planner's graph vertices in PlanResult::reach_m.
  /// Extra clearance for the OMPL search: a rest-to-rest move swings the ball back a little before it
  /// goes, so polylines hugging a wall would not survive as trajectories. When that fails, the search
  /// is repeated with none (narrow doors).
  double search_margin_m = 0.05;
  double keyframe_spacing_m = kDefaultKeyframeSpacing_m;  ///< As PlannerOptions::keyframe_spacing_m.
};

/// From any measured start to a goal state on the map, with keyframes from an OMPL geometric
/// planner. `limits` are the lean and speed limits of the trajectory.
[[nodiscard]] PlanResult plan_with_ompl(const FlatConstants& k, const PlanningMap& map, const ChainLimits& limits,
                                        const PlanarState& start, const PlanGoal& goal,
                                        const OmplPlanOptions& options = {});

}  // namespace flatnav
