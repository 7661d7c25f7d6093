#pragma once
// A margin off obstacles where the map has room for it. The plan is sought for
// the footprint grown by the margin first; only where that footprint cannot get
// from the start to the goal (a passage narrower than the grown footprint, or a
// start or goal nearer a wall than the margin) is it sought for the footprint
// itself, and the report says where it then passes closest. Planner-agnostic:
// the caller says how to plan on a map (a lattice planner, an OMPL source).

#include <array>
#include <functional>

#include "flatnav/planner/plan_result.hpp"
#include "flatnav/planner/planning_map.hpp"
#include "flatnav/planner/planning_problem.hpp"

namespace flatnav {

/// The default margin (m) a plan keeps between its footprint and every obstacle where it can: a robot
/// that tracks its plan to about a centimetre does not touch.
inline constexpr double kDefaultMargin_m = 0.05;

/// How closely a plan passes obstacles, against the margin it was asked to keep.
struct MarginReport {
  double margin_m = 0.0;  ///< The margin asked.
  /// True when the plan was found for the footprint grown by the margin: it keeps margin_m (less the
  /// collision check's 1 mm tolerance) off every obstacle. False: no such plan exists from this start
  /// to this goal (or none was found in the budget), and the plan is the plain footprint's.
  bool kept = true;
  /// The plan's smallest footprint clearance, exact (the smallest of the exact clearances every 10 ms,
  /// about a centimetre of travel, refined between its neighbouring instants).
  double tightest_gap_m = 0.0;
  double tightest_time_s = 0.0;              ///< When, on the chain's clock.
  std::array<double, 2> tightest_point_m{};  ///< Where the footprint's centre is then (map frame).
};

struct MarginPlan {
  PlanResult plan;  ///< Its min_clearance_m is the plain footprint's; planning_time_ms sums the attempts'
                    ///< own (a map built when needed is not in it).
  MarginReport margin;
};

/// Plans `problem` keeping `margin_m` off obstacles where the map allows. `grown` is the planning map
/// of the footprint grown by margin_m (its radius less margin_m is the footprint's), `plain` gives the footprint's own
/// (called only when needed, so that a caller may build it then). `plan_on` plans a problem on one of them. The grown
/// map is used when the start and the goal lie in one of its components; when that plan fails, or they do not, the
/// plain map is, with what is left of the problem's time budget. margin_m <= 0: the plain map only (and `grown` may be
/// the plain map itself).
[[nodiscard]] MarginPlan plan_keeping_margin(
    const FlatConstants& k, const PlanningProblem& problem, double margin_m, const PlanningMap& grown,
    const std::function<const PlanningMap&()>& plain,
    const std::function<PlanResult(const PlanningMap&, const PlanningProblem&)>& plan_on);

/// Where `chain` brings a footprint of `footprint_radius_m` closest to the obstacles of `field`, against
/// `margin_m`; `kept` as the caller found it.
[[nodiscard]] MarginReport margin_report(const FlatConstants& k, const ClearanceField& field, double footprint_radius_m,
                                         const Chain& chain, double margin_m, bool kept);

}  // namespace flatnav
