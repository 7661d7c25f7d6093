#pragma once
// Re-planning from a measured state inside one control step: rather than search
// again, regenerate one segment from the measured state (position, velocity,
// lean, lean rate) to the full state of the current plan at one of its coming
// keyframes, so the robot rejoins its plan. The segment is the minimum-crackle
// nonic with all ten conditions fixed, over the time left until that keyframe,
// stretched when the lean limit needs it; it must keep the speed limit (or not
// go faster than the robot already does) and clear the map (continuous check).
// The candidate arriving least late wins. When no candidate fits, the robot
// stops instead, by a stopping trajectory checked against the map.

#include <optional>

#include "flatnav/planner/plan_result.hpp"
#include "flatnav/planner/planning_map.hpp"
#include "flatnav/primitives/chain.hpp"
#include "flatnav/primitives/limits.hpp"
#include "flatnav/primitives/stopping.hpp"

namespace flatnav {

struct RejoinOptions {
  /// The targets are the plan's keyframes and points evenly inside its segments longer than this (a
  /// rejoin's own segment, a slow stretch), at most this far apart: a push need not aim at a far keyframe.
  double max_target_spacing_s = 1.5;
  double min_lead_s = 0.6;  ///< Targets sooner than this are not tried (too abrupt).
  double max_lead_s = 6.0;  ///< Nor later than this (plus the first one after, if none is in between).
  int max_candidates = 8;
  /// When no keyframe can be rejoined within the normal lean limit (a hard push), try again within
  /// the limits' emergency plan limit (Limits::emergency_plan_lean_rad).
  bool use_emergency_limit = true;
  /// ... and then the speed may pass its limit by this factor for the rejoining segment (a plan that
  /// cruises at the limit cannot be caught up with otherwise).
  double emergency_speed_factor = 1.15;
};

struct Rejoin {
  RecoveryStatus status = RecoveryStatus::kNoRejoin;  ///< kOk, kNoRejoin or kInvalidState.
  Chain chain;             ///< From the measured state at t_plan_s to the plan's end (valid when kOk).
  double delay_s = 0.0;    ///< How much later than the old plan it ends.
  int candidates = 0;      ///< Targets tried.
  bool emergency = false;  ///< It needed the emergency lean limit.
};

/// Rejoins `plan` (its start_time_s on the same clock as t_plan_s) from the measured state at t_plan_s, clear of the
/// map for its footprint, within limits.normal (else, with options.use_emergency_limit, within the
/// emergency plan limit). kNoRejoin when no target can be reached within the limits
/// without touching the map: then stop and plan again.
[[nodiscard]] Rejoin rejoin_plan(const FlatConstants& k, const PlanningMap& map, const Chain& plan, double t_plan_s,
                                 const PlanarState& measured, const Limits& limits, const RejoinOptions& options = {});

/// A stop checked against the map. When kOk its chain starts at t = 0 at the measured state and ends
/// at rest: one segment (straight, or swerving to a point beside the straight stop's end), or two
/// (braking: the lean brought to a share of the emergency limit against the motion, or turned 30 or
/// 60 degrees off it so that the stop swerves, then released).
struct CheckedStop {
  RecoveryStatus status = RecoveryStatus::kNoSafeStop;  ///< kOk, kNoSafeStop or kInvalidState.
  Chain chain;
  bool emergency = false;  ///< It needs the emergency lean limit.
};

/// The stop from the measured state that clears the map for its footprint: within the normal lean
/// limit, else within the emergency plan limit (Limits::emergency_plan_lean_rad; shorter), else swerving to a point
/// beside the straight stop, else braking (two segments; the first of 36 straight against the motion, gentlest first,
/// that clears, whose run-out is 0.5 to 0.75 of the straight stop's; else, turned off it by 30 degrees either way, then
/// 60, the 12 nearest the limit for each turn, 48 in all); when none clears and `bare_footprint_radius_m` is below the
/// map's footprint (which holds a tracking margin), the same with the bare footprint, the clearest braking stop then;
/// when still none clears, the straight stop; when not even the emergency limit holds, the fixed-duration stop leaning
/// least.
[[nodiscard]] CheckedStop map_checked_stop(const FlatConstants& k, const PlanningMap& map, const PlanarState& measured,
                                           const Limits& limits, double bare_footprint_radius_m = 0.0);

/// Within `fraction` of the limits: the speed and the combined lean.
[[nodiscard]] bool within_limits(const PlanarState& state, const ChainLimits& limits, double fraction = 1.0);

/// How a plan starts from a state past the speed or lean limit (a hard push): slowing, within the
/// emergency plan limit, until the robot is back within 90% of both limits, where a plan within them
/// can take over. One segment to steady upright motion along its own heading at 90% of the speed
/// limit when it clears the map; else the map-checked stop, cut where the robot is back inside.
struct BrakingPrefix {
  Chain chain;      ///< From the state (t = 0) to `end`.
  PlanarState end;  ///< Within 90% of the limits.
  bool emergency = false;
  double clearance_m = 0.0;  ///< The chain's least footprint clearance, by its check.
};

/// The braking prefix from `state`, clear of the map for its footprint; nullopt when no clear stop
/// brings the robot back within the limits.
[[nodiscard]] std::optional<BrakingPrefix> brake_into_limits(const FlatConstants& k, const PlanningMap& map,
                                                             const PlanarState& state, const Limits& limits);

/// `onward` (a plan from prefix.end) started with the prefix: its segments, its start keyframe, its
/// clearance, and braking_s. An onward plan that is not ok is returned as it is.
[[nodiscard]] PlanResult after_braking(const FlatConstants& k, const BrakingPrefix& prefix, PlanResult onward);

}  // namespace flatnav
