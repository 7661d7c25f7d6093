#include "flatnav/planner/planning_problem.hpp"

#include <cmath>

namespace flatnav {
namespace {

std::string first_problem(const PlanningProblem& p) {
  if (!finite(p.start)) return "start: every component must be finite";
  for (double v : {p.goal.position_m[0], p.goal.position_m[1], p.goal.velocity_mps[0], p.goal.velocity_mps[1]})
    if (!std::isfinite(v)) return "goal: position and velocity must be finite";
  if (!(p.termination.time_budget_ms >= 0.0)) return "termination.time_budget_ms must be >= 0";
  if (p.termination.max_expansions < 0) return "termination.max_expansions must be >= 0";
  if (p.limits) {
    const Limits& l = *p.limits;
    if (!(l.normal.lean_limit_rad > 0.0) || !std::isfinite(l.normal.lean_limit_rad))
      return "limits.normal.lean_limit_rad must be positive and finite";
    if (std::isnan(l.normal.speed_limit_mps)) return "limits.normal.speed_limit_mps must not be NaN";
    if (!(l.emergency_lean_rad >= 0.0) || !std::isfinite(l.emergency_lean_rad))
      return "limits.emergency_lean_rad must be >= 0 and finite";
    if (!(l.gravity_mps2 > 0.0) || !std::isfinite(l.gravity_mps2)) return "limits.gravity_mps2 must be positive";
  }
  return {};
}

}  // namespace

Validation PlanningProblem::validate() const { return Validation::from_problem(first_problem(*this)); }

PlanningProblem planning_problem(const PlanarState& start, const std::array<double, 2>& goal_m) {
  PlanningProblem problem;
  problem.start = start;
  problem.goal.position_m = goal_m;
  return problem;
}

}  // namespace flatnav
