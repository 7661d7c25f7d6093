#pragma once
// One planning query, whatever the planner (as OMPL's ProblemDefinition, ruckig's InputParameter):
// where the robot is, where it should end, the limits the plan keeps, and when to give up. A planner's
// plan(problem, options) answers it; its options say how it searches, never what it is asked.

#include <functional>
#include <optional>
#include <string>

#include "flatnav/planner/plan_result.hpp"
#include "flatnav/primitives/flat_map.hpp"
#include "flatnav/primitives/limits.hpp"
#include "flatnav/primitives/status.hpp"

namespace flatnav {

/// When a query ends without (a better) plan (as OMPL's PlannerTerminationCondition): its time
/// budget, the search's expansion cap, or a caller's request.
struct Termination {
  double time_budget_ms = 2000.0;        ///< A deadline for the whole query from its call, smoothing included.
  long max_expansions = 2000000;         ///< Lattice states expanded, at most.
  std::function<bool()> stop_requested;  ///< Optional: polled during the search; true ends it (as the budget).
};

struct PlanningProblem {
  PlanarState start{};  ///< The measured state (both axes), or a state at rest.
  PlanGoal goal;        ///< A position, and a velocity held there (zero: at rest).
  /// The limits the plan keeps. The lattice planner plans within its library's lattice limits, which
  /// must not exceed limits->normal; the emergency limit lets a start past the normal limits (a hard
  /// push) brake back within them first (PlanResult::braking_s). Unset: the library's limits, and a
  /// start past them finds no plan.
  std::optional<Limits> limits;
  Termination termination;

  /// kOk, or kInvalidInput and the first problem: a start or goal that is not finite, a negative or
  /// NaN budget, a negative expansion cap, limits that are not positive.
  [[nodiscard]] Validation validate() const;
};

/// A problem from `start` to `goal` at rest.
[[nodiscard]] PlanningProblem planning_problem(const PlanarState& start, const std::array<double, 2>& goal_m);

}  // namespace flatnav
