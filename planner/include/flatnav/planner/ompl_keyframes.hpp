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
#include "flatnav/planner/planning_problem.hpp"
#include "flatnav/planner/trajectory_builder.hpp"

namespace flatnav {

enum class OmplKeyframeSource { kRrtConnect, kBitStar, kPrmStar };

/// "rrtconnect", "bitstar", "prmstar" (as in `--planner ompl-...`); nullopt for anything else.
[[nodiscard]] std::optional<OmplKeyframeSource> parse_ompl_source(const std::string& name);

struct OmplPlanOptions {
  OmplKeyframeSource source = OmplKeyframeSource::kRrtConnect;
  bool smooth = true;
  bool record_reach = false;  ///< Keep the planner's graph vertices in PlanResult::reach_m.
  /// Extra clearance for the OMPL search: a rest-to-rest move swings the ball back a little before it
  /// goes, so polylines hugging a wall would not survive as trajectories. When that fails, the search
  /// is repeated with none (narrow doors).
  double search_margin_m = 0.05;
  double keyframe_spacing_m = kDefaultKeyframeSpacing_m;  ///< As PlannerOptions::keyframe_spacing_m.
};

/// From problem.start (any measured state) to problem.goal on the map, with keyframes from an OMPL
/// geometric planner; the trajectory keeps problem.limits->normal. The time budget is the whole
/// call's (BIT* and PRM* use their share of it to improve). kInvalidProblem when the problem fails
/// validate() or has no limits (there is no library to take them from).
[[nodiscard]] PlanResult plan_with_ompl(const FlatConstants& k, const PlanningMap& map, const PlanningProblem& problem,
                                        const OmplPlanOptions& options = {});

}  // namespace flatnav
