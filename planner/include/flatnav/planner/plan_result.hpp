#pragma once
// What every planner shares, whatever its keyframe source (the lattice, the
// grid path, OMPL): the goal of a query, the status of its answer, and the
// result, a chain that starts at the measured state.

#include <array>
#include <vector>

#include "flatnav/planner/status.hpp"
#include "flatnav/primitives/chain.hpp"

namespace flatnav {

/// Where a plan's keyframes came from.
enum class KeyframeSource {
  kLattice,  ///< The lattice search over motion primitives.
  kGrid,     ///< The footprint's 2-D grid path, where the lattice could not thread a passage.
  kOmpl,     ///< An OMPL geometric planner's polyline.
};

/// "lattice", "grid", "ompl": as the JSON reports it.
[[nodiscard]] const char* to_string(KeyframeSource source);

/// Where the plan ends: a position, and a velocity (zero: at rest) held steady and upright there.
struct PlanGoal {
  std::array<double, 2> position_m{};
  std::array<double, 2> velocity_mps{};
};

struct PlanResult {
  PlanStatus status = PlanStatus::kGoalUnreachable;
  KeyframeSource source = KeyframeSource::kLattice;
  Chain chain;                                     ///< Valid when kOk; starts at t = 0 at the start state.
  ChainLimits limits;                              ///< The lean and speed limits the chain keeps.
  std::vector<std::array<double, 2>> keyframes_m;  ///< Positions the keyframe source went through.
  long expansions = 0;
  double planning_time_ms = 0.0;
  double min_clearance_m = 0.0;               ///< Of the final chain, by the continuous check.
  bool smoothed = false;                      ///< False when the primitives themselves were kept.
  double final_weight = 0.0;                  ///< Heuristic weight of the search that found the plan kept.
  int solutions = 0;                          ///< Plans found (more than one only in anytime mode).
  std::vector<std::array<float, 2>> reach_m;  ///< Expanded positions, when options.record_reach.
  /// > 0: the start was past the limits, and the chain brakes back within them this long first.
  double braking_s = 0.0;

  [[nodiscard]] bool ok() const { return status == PlanStatus::kOk; }
};

}  // namespace flatnav
