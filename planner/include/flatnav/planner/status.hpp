#pragma once
// The planner's two statuses: how a planning query ended (PlanStatus, every planner and keyframe
// source alike), and how a recovery from a disturbance ended (RecoveryStatus: a rejoin of the plan
// or a map-checked stop). Math routines below report a SolveStatus (flatnav/primitives/status.hpp).

namespace flatnav {

enum class PlanStatus {
  kOk,                 ///< A plan: a checked chain from the start state to the goal.
  kInvalidProblem,     ///< The problem fails PlanningProblem::validate (a NaN, a negative budget, ...), or
                       ///< asks for tighter limits than the planner's library was made within.
  kStartInCollision,   ///< The footprint at the start touches an obstacle (or leaves the map).
  kGoalInCollision,    ///< The footprint at the goal touches an obstacle (or leaves the map).
  kGoalUnreachable,    ///< The footprint cannot reach the goal: another component of its grid.
  kStartPastLimits,    ///< The start is past the speed or lean limit and no stop within the emergency
                       ///< limit brings it back within them clear of the map.
  kBudgetExhausted,    ///< The time or expansion budget was spent (or a stop requested) before a plan was found.
  kSmoothingFailed,    ///< No collision-free chain could be built from the keyframes.
  kRejectedByChecker,  ///< The plan passes a state or motion the problem's own validity checker rejects (OMPL).
};

/// A short phrase for one-line messages and JSON reports ("ok", "the goal is unreachable", ...).
[[nodiscard]] constexpr const char* to_string(PlanStatus status) {
  switch (status) {
    case PlanStatus::kOk: return "ok";
    case PlanStatus::kInvalidProblem: return "the planning problem is invalid";
    case PlanStatus::kStartInCollision: return "the start is in collision";
    case PlanStatus::kGoalInCollision: return "the goal is in collision";
    case PlanStatus::kGoalUnreachable: return "the goal is unreachable";
    case PlanStatus::kStartPastLimits:
      return "the start is past the limits and no stop brings it back clear of the map";
    case PlanStatus::kBudgetExhausted: return "the planning budget is exhausted";
    case PlanStatus::kSmoothingFailed: return "no collision-free trajectory could be built";
    case PlanStatus::kRejectedByChecker: return "the plan passes a state the problem's validity checker rejects";
  }
  return "unknown";
}

enum class RecoveryStatus {
  kOk,            ///< A trajectory from the measured state: back onto the plan, or to rest.
  kNoRejoin,      ///< No point of the plan can be rejoined within the limits clear of the map.
  kNoSafeStop,    ///< No stopping trajectory could be computed, not even within the emergency limit.
  kInvalidState,  ///< The measured state is not finite.
};

/// A short phrase for one-line messages and JSON reports.
[[nodiscard]] constexpr const char* to_string(RecoveryStatus status) {
  switch (status) {
    case RecoveryStatus::kOk: return "ok";
    case RecoveryStatus::kNoRejoin: return "no point of the plan can be rejoined within the limits";
    case RecoveryStatus::kNoSafeStop: return "no stopping trajectory could be computed";
    case RecoveryStatus::kInvalidState: return "the measured state is not finite";
  }
  return "unknown";
}

}  // namespace flatnav
