#pragma once
// From keyframe positions found by any search (the lattice, an OMPL geometric
// planner) to one collision-free C4 trajectory: the keyframes become one chain,
// re-timed for least time plus crackle within the lean and speed limits and
// re-checked continuously; where the smooth chain touches an obstacle, the
// keyframes around the contact are pinned to a velocity and it is re-solved.
// A fallback chain (the search's own segments) is kept when it is faster or
// when smoothing cannot avoid the obstacle.

#include <array>
#include <optional>
#include <vector>

#include "flatnav/maps/clearance.hpp"
#include "flatnav/primitives/chain.hpp"

namespace flatnav {

/// An interior keyframe: a position the trajectory passes, and the velocity it is pinned to when the
/// smooth chain cuts a corner near it (for lattice keyframes their lattice velocity, else rest).
struct WaypointHint {
  std::array<double, 2> position_m{};
  std::array<double, 2> pin_velocity_mps{};
};

struct TrajectoryBuildRequest {
  AxisState start_x, start_y;                 ///< The measured start state; t = 0.
  std::vector<WaypointHint> waypoints;        ///< Interior keyframes, in order.
  std::array<double, 2> goal_m{};
  std::array<double, 2> goal_velocity_mps{};  ///< Steady (upright) at the goal; zero: at rest.
  ChainLimits limits;
  double footprint_radius_m = 0.0;
  std::optional<Chain> fallback;              ///< Segments from the search, already feasible (may be unchecked).
  bool smooth = true;
};

struct TrajectoryBuild {
  bool ok = false;
  Chain chain;                 ///< Starts at t = 0 at the start state; valid when ok.
  double min_clearance_m = 0;  ///< Of the chain, by the continuous check.
  bool smoothed = false;       ///< True when the re-timed chain was kept, false for the fallback.
};

/// The trajectory of the request on the field (see the file comment). Not ok when neither the smooth
/// chain nor the fallback is collision-free.
[[nodiscard]] TrajectoryBuild build_trajectory(const FlatConstants& k, const ClearanceField& field,
                                               const TrajectoryBuildRequest& request);

/// Keyframe of a steady state: position, velocity, and upright (no lean, lean rate or lean acceleration).
[[nodiscard]] Keyframe steady_keyframe(const std::array<double, 2>& position_m, const std::array<double, 2>& velocity_mps);

}  // namespace flatnav
