#pragma once
// From keyframe positions found by any search (the lattice, the footprint's
// grid path, an OMPL geometric planner) to one collision-free C4 trajectory:
// the keyframes become one chain whose timing the optimizer chooses with the
// lean and speed limits inside (auto_time_chain), checked continuously. Where
// the smooth chain touches an obstacle, a keyframe is added in that interval at
// the position the search's own segment had there (so the chain follows the
// checked motion more closely), and past a few of those the keyframes around
// the contact are pinned to a velocity. Where it keeps touching beside the start
// or the goal, the search's own first or last segment is kept and the rest
// smoothed. The search's own segments (the fallback) are the result only when
// no smooth chain avoids the obstacle.

#include <array>
#include <optional>
#include <vector>

#include "flatnav/planner/plan_result.hpp"
#include "flatnav/planner/planning_map.hpp"
#include "flatnav/primitives/auto_timing.hpp"
#include "flatnav/primitives/chain.hpp"
#include "flatnav/primitives/deadline.hpp"

namespace flatnav {

/// The keyframe spacing the planners use unless told otherwise (TrajectoryBuildRequest::keyframe_spacing_m):
/// divided intervals, and the waypoints they let be pulled, give the timing room to shorten plans
/// (bench_planner's *_NoDivision rows compare).
inline constexpr double kDefaultKeyframeSpacing_m = 1.6;

/// An interior keyframe: a position the trajectory passes, and the velocity it is pinned to when the
/// smooth chain cuts a corner near it (for lattice keyframes their lattice velocity, else rest).
struct WaypointHint {
  std::array<double, 2> position_m{};
  std::array<double, 2> pin_velocity_mps{};
};

struct TrajectoryBuildRequest {
  PlanarState start;                    ///< The measured start state; t = 0.
  std::vector<WaypointHint> waypoints;  ///< Interior keyframes, in order.
  std::array<double, 2> goal_m{};
  std::array<double, 2> goal_velocity_mps{};  ///< Steady (upright) at the goal; zero: at rest.
  ChainLimits limits;
  /// Segments from the search, already feasible (may be unchecked). When it has one segment per
  /// keyframe interval (start, waypoints..., goal), its positions guide the smoothing at contacts.
  std::optional<Chain> fallback;
  bool smooth = true;
  /// Keyframe intervals longer than this (m) whose straight line keeps 0.15 m more than the footprint
  /// are divided into equal pieces no longer (their ends on the search's motion where it is given):
  /// the chain cruises through close keyframes and only bells between far ones (one nonic from rest
  /// to rest over 10 m takes 2.2 times the lean- and speed-limited bound; in pieces of 1.25 m, 1.2).
  /// Each piece is one more segment for the timing optimizer. <= 0: no division (and no pulled
  /// waypoints); division pieces are never shorter than 0.25 m. The planners pass
  /// kDefaultKeyframeSpacing_m unless told otherwise.
  double keyframe_spacing_m = 0.0;
  /// Keyframes 0.15, 0.4 and 0.75 m from a start at rest and before a goal at rest, where the line
  /// there keeps 0.2 m more than the footprint (a brisk start swings the ball back about 9 cm): the
  /// chain can then lean to the limit at once, as a time-optimal motion does.
  bool ramp_keyframes = true;
  /// Waypoints that a straight line with 0.15 m of room past the footprint can skip (up to 8 m) are
  /// left out: the chain follows the lines, divided by keyframe_spacing_m, not a lattice's zig-zag.
  /// Only with a keyframe spacing (an undivided 8 m line is one slow bell of speed).
  bool pull_waypoints = true;
  /// When > 0, the smooth chain must also clear obstacles by its braking distance v^2 / (2 a) at its
  /// speed (as the lattice primitives do with PlannerOptions::braking_decel_mps2): intervals that pass
  /// nearer are given a speed limit of their own and the chain is timed again.
  double braking_decel_mps2 = 0.0;
  double timing_tolerance = 1e-4;  ///< AutoTimingOptions::relative_tolerance of the chain's timing.
  TimingMethod timing_method = TimingMethod::kSequentialQp;  ///< AutoTimingOptions::method of its timing.
  /// The build's deadline: smoothing stops where it passes (no round starts after it, and a round
  /// under way is dropped), and the fallback is returned instead; without a fallback, kBudgetExhausted.
  Deadline deadline;
  /// The fallback's least clearance when the search checked every one of its segments already (a
  /// lattice path: each primitive was checked as it was expanded): the fallback then needs no check.
  std::optional<double> fallback_clearance_m;
};

struct TrajectoryBuild {
  PlanStatus status = PlanStatus::kSmoothingFailed;  ///< kOk, kSmoothingFailed or kBudgetExhausted.
  Chain chain;                                       ///< Starts at t = 0 at the start state; valid when kOk.
  double min_clearance_m = 0;                        ///< Of the chain, by the continuous check.
  bool smoothed = false;  ///< True when the re-timed chain was kept (its first or last segment may be
                          ///< the search's own, kept beside a wall), false for the fallback.
  int timing_rounds = 0;  ///< Chain timings (auto_time_chain) the smoothing rounds ran, over all attempts.
};

/// The trajectory of the request on the map, for the map's footprint (see the file comment).
/// kSmoothingFailed when neither the smooth chain nor the fallback is collision-free;
/// kBudgetExhausted when the deadline passed before either was complete.
[[nodiscard]] TrajectoryBuild build_trajectory(const FlatConstants& k, const PlanningMap& map,
                                               const TrajectoryBuildRequest& request);

/// Keyframe of a steady state: position, velocity, and upright (no lean, lean rate or lean acceleration).
[[nodiscard]] Keyframe steady_keyframe(const std::array<double, 2>& position_m,
                                       const std::array<double, 2>& velocity_mps);

/// Segments along a polyline stopping at every vertex: each a straight rest-to-rest move (the first
/// from the measured start state), the last one reaching the goal state. With a map, each segment
/// is checked and, where it touches, re-made with a gentler lean (down to 1/16 of the limit): a
/// rest-to-rest move swings the ball back before it goes, by about 1 m per radian of lean, so a
/// gentler one stays nearer its line. nullopt when a segment cannot be made (or kept clear).
/// Also nullopt once `deadline` passes.
[[nodiscard]] std::optional<Chain> rest_to_rest_chain(const FlatConstants& k, const ChainLimits& limits,
                                                      const PlanarState& start,
                                                      const std::vector<std::array<double, 2>>& vertices,
                                                      const std::array<double, 2>& goal_velocity_mps,
                                                      const PlanningMap* map = nullptr, const Deadline& deadline = {});

}  // namespace flatnav
