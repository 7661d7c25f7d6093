#include "flatnav/planner/replan.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <optional>
#include <span>
#include <utility>
#include <vector>

#include "flatnav/maps/collision.hpp"
#include "flatnav/primitives/keyframe.hpp"
#include "flatnav/primitives/planar_extrema.hpp"
#include "flatnav/primitives/time_scaling.hpp"
#include "flatnav/primitives/trajectory_sampling.hpp"

namespace flatnav {
namespace {

/// A stop as the search for one computes it (CheckedStop is what it returns).
struct StopCandidate {
  SolveStatus status = SolveStatus::kInvalidInput;
  Chain chain;
  bool emergency = false;
};

/// A point of the plan a rejoin may aim at: inside segment `segment` at `within_s` from its start, or
/// at its end (within_s equal to its duration: a keyframe).
struct RejoinTarget {
  double time_s;  ///< On the plan's clock.
  std::size_t segment;
  double within_s;
};

/// The plan's rejoin targets from t_plan_s + options.min_lead_s, in time order: every keyframe, and
/// points evenly inside each segment longer than options.max_target_spacing_s; up to options.max_candidates,
/// none beyond options.max_lead_s but the first.
std::vector<RejoinTarget> rejoin_targets(const Chain& plan, double t_plan_s, const RejoinOptions& options) {
  std::vector<RejoinTarget> targets;
  double start_s = plan.start_time_s;
  for (std::size_t i = 0; i < plan.segments.size(); ++i) {
    const double duration_s = plan.segments[i].duration_s();
    // At most kMostPieces a segment (a tiny spacing, or a segment over 96 s long, gets fewer): the
    // candidates are capped at options.max_candidates anyway.
    constexpr double kMostPieces = 64.0;
    const double spacing_s = options.max_target_spacing_s;
    const double wanted = spacing_s > 0.0 ? std::ceil(duration_s / spacing_s - 1e-9) : 1.0;
    const int pieces = wanted >= 1.0 ? static_cast<int>(std::min(wanted, kMostPieces)) : 1;  // NaN: 1
    for (int p = 1; p <= pieces; ++p) {
      const double within_s = p == pieces ? duration_s : duration_s * p / pieces;
      const double lead = start_s + within_s - t_plan_s;
      if (lead < options.min_lead_s) continue;
      if (static_cast<int>(targets.size()) >= options.max_candidates || (lead > options.max_lead_s && !targets.empty()))
        return targets;
      targets.push_back({start_s + within_s, i, within_s});
    }
    start_s += duration_s;
  }
  return targets;
}

/// The best rejoin at one lean limit. The speed may not rise above the limit or the measured speed.
Rejoin rejoin_within(const FlatConstants& k, const PlanningMap& map, const Chain& plan, double t_plan_s,
                     const PlanarState& measured, const ChainLimits& limits, const RejoinOptions& options) {
  Rejoin best;
  const double speed_bound =
      std::max(limits.speed_limit_mps, std::hypot(measured.x.v_mps, measured.y.v_mps)) * (1.0 + 1e-3);
  const Keyframe from = keyframe_at_state(0.0, measured);
  double best_delay = 1e300;
  std::optional<RejoinTarget> best_target;
  PlanarSegment best_segment;
  for (const RejoinTarget& target : rejoin_targets(plan, t_plan_s, options)) {
    const double lead = target.time_s - t_plan_s;
    ++best.candidates;
    // The plan's full state there.
    const Keyframe to = keyframe_at_state(0.0, segment_state(k, plan.segments[target.segment], target.within_s));
    // On schedule if it can; else a little later, so a robot pushed back need not race to catch up.
    std::optional<PlanarSegment> found;
    for (double scale : {1.0, 1.4, 2.0}) {
      if ((scale - 1.0) * lead >= best_delay) break;
      const StretchResult s = stretch_to_lean_limit(k, planar_problem(from, to), scale * lead, limits.lean_limit_rad);
      if (s.status != SolveStatus::kOk || s.segment.duration_s() - lead >= best_delay) continue;
      if (limits.speed_limit_mps > 0.0 && max_speed_mps(s.segment, k) > speed_bound) continue;
      if (!collision_free(k, map, s.segment)) continue;
      found = s.segment;
      break;
    }
    if (!found) continue;
    best_delay = found->duration_s() - lead;
    best_target = target;
    best_segment = *found;
    if (best_delay < 1e-6) break;  // on schedule: nothing later can beat it
  }
  if (!best_target) return best;
  best.status = RecoveryStatus::kOk;
  best.delay_s = best_delay;
  best.chain.start_time_s = t_plan_s;
  const std::size_t joined = best_target->segment;
  const PlanarSegment& inside = plan.segments[joined];
  const bool at_keyframe = best_target->within_s >= inside.duration_s();
  best.chain.segments.reserve(plan.segments.size() - joined + 1);
  best.chain.segments.push_back(best_segment);
  if (!at_keyframe) best.chain.segments.push_back(tail(inside, best_target->within_s));
  best.chain.segments.insert(best.chain.segments.end(), plan.segments.begin() + static_cast<long>(joined) + 1,
                             plan.segments.end());
  return best;
}

}  // namespace

Rejoin rejoin_plan(const FlatConstants& k, const PlanningMap& map, const Chain& plan, double t_plan_s,
                   const PlanarState& measured, const Limits& limits, const RejoinOptions& options) {
  if (!finite(measured)) {
    Rejoin invalid;
    invalid.status = RecoveryStatus::kInvalidState;
    return invalid;
  }
  const ChainLimits& normal_limits = limits.normal;
  Rejoin normal = rejoin_within(k, map, plan, t_plan_s, measured, normal_limits, options);
  const double emergency_rad = limits.emergency_plan_lean_rad();
  if (normal.status == RecoveryStatus::kOk || !options.use_emergency_limit ||
      !(emergency_rad > normal_limits.lean_limit_rad))
    return normal;
  Rejoin emergency =
      rejoin_within(k, map, plan, t_plan_s, measured,
                    {emergency_rad, normal_limits.speed_limit_mps * options.emergency_speed_factor}, options);
  emergency.emergency = emergency.status == RecoveryStatus::kOk;
  emergency.candidates += normal.candidates;
  return emergency;
}

namespace {

/// The straight stops from the measured state (final position free): within the normal lean limit
/// (or the emergency one when the normal cannot be met), and within the emergency one.
struct StraightStops {
  StoppingTrajectory normal, emergency;

  /// The shortest that could be solved: the emergency one when there is one.
  [[nodiscard]] const StoppingTrajectory& shortest() const {
    return emergency.status == SolveStatus::kOk ? emergency : normal;
  }
};

StraightStops straight_stops(const FlatConstants& k, const PlanarState& measured, double lean_limit_rad,
                             double emergency_lean_limit_rad) {
  StraightStops stops;
  stops.normal = stopping_trajectory(k, measured, lean_limit_rad, emergency_lean_limit_rad);
  if (!stops.normal.emergency) {
    stops.emergency = stopping_trajectory(k, measured, emergency_lean_limit_rad, emergency_lean_limit_rad);
    stops.emergency.emergency = true;
  }
  return stops;
}

/// A one-segment stop as a chain from t = 0.
StopCandidate as_checked(const StoppingTrajectory& stop) {
  return {stop.status, Chain{{stop.segment}, 0.0}, stop.emergency};
}

/// Braking stops: the lean brought to a share of the emergency limit against the motion, or turned
/// off it (lean rate zero there), after a ramp, then released to rest (final position free). The
/// single minimum-crackle stop spreads its lean over a smooth bump; holding the lean at the limit
/// stops sooner (the tests of map_checked_stop compare run-outs). The table is a small cover of the
/// ramps (0.1-0.5 s), releases (0.2-2 s) and shares (0.6-1) that give the shortest run-outs from 0.2
/// to 1 m/s, with (0.2, 0.85) for the turned stops that swerve round a corner (below).
struct BrakingTiming {
  double ramp_s, release_s;
};
constexpr BrakingTiming kBrakingTimings[] = {{0.1, 0.4},  {0.15, 0.5}, {0.2, 0.6},   {0.2, 0.7},
                                             {0.25, 0.7}, {0.2, 0.85}, {0.25, 0.85}, {0.3, 0.85},
                                             {0.3, 1.0},  {0.35, 1.0}, {0.4, 1.2},   {0.5, 1.4}};
constexpr double kBrakingLeanShares[] = {0.6, 0.8, 0.97};
/// Where the lean is held, turned from straight against the motion (either way): turned, the stop
/// swerves as it brakes, and clears a corner that every straight stop touches (the test
/// WhereBrakingStraightBackTouchesACornerABrakingStopTurnedOffItSwervesClear). Turned, only the lean
/// nearest the limit is tried: it is both the hardest braking and the widest swerve.
struct BrakingTurn {
  double turn_rad;
  bool every_share;  ///< Every share of kBrakingLeanShares, or only the largest.
};
constexpr BrakingTurn kBrakingTurns[] = {
    {0.0, true}, {M_PI / 6, false}, {-M_PI / 6, false}, {M_PI / 3, false}, {-M_PI / 3, false}};

/// The braking stops from the measured state with the lean held `turn.turn_rad` off straight against
/// the motion that keep the emergency lean limit (chains from t = 0), gentlest lean share first, then
/// quickest (straight: up to 36; turned: up to 12), appended to `stops`.
void add_braking_stops(const FlatConstants& k, const PlanarState& measured, double emergency_lean_limit_rad,
                       const BrakingTurn& turn, ChainSolver& solver, std::vector<Chain>& stops) {
  const double speed = std::hypot(measured.x.v_mps, measured.y.v_mps);
  if (!(speed > 1e-3)) return;  // standing: nothing to brake
  ChainSolution s;
  const double back_x = -measured.x.v_mps / speed, back_y = -measured.y.v_mps / speed;
  const double c = std::cos(turn.turn_rad), sn = std::sin(turn.turn_rad);
  const std::array<double, 2> against{c * back_x - sn * back_y, sn * back_x + c * back_y};
  std::array<Keyframe, 3> keyframes{keyframe_at_state(0.0, measured), Keyframe{}, Keyframe{}};
  for (int axis = 0; axis < 2; ++axis) keyframes[2].axes[axis] = KeyframeAxis{std::nullopt, 0.0, 0.0, 0.0, 0.0};
  const std::span<const double> shares =
      turn.every_share ? std::span(kBrakingLeanShares) : std::span(kBrakingLeanShares).last(1);
  for (double share : shares) {
    for (int axis = 0; axis < 2; ++axis) {
      keyframes[1].axes[axis] =
          KeyframeAxis{std::nullopt, std::nullopt, share * emergency_lean_limit_rad * against[axis], 0.0, std::nullopt};
    }
    for (const BrakingTiming& timing : kBrakingTimings) {
      const std::array<double, 2> durations_s{timing.ramp_s, timing.release_s};
      if (solver.solve(k, keyframes, durations_s, s) != SolveStatus::kOk ||
          max_combined_lean_rad(s.chain, k.gravity_mps2) > emergency_lean_limit_rad) {
        continue;
      }
      stops.push_back(s.chain);
      stops.back().start_time_s = 0.0;
    }
  }
}

/// Which of the braking stops that clear to take.
enum class BrakingPick {
  kFirst,     ///< In their order: the gentlest (it keeps the tracking margin, which is room enough).
  kClearest,  ///< The one keeping the most room (the bare footprint: no margin is left to spend).
};

/// The braking stop that keeps the footprint `radius_m` clear, by `pick`. kOk only when one clears.
StopCandidate pick_braking_stop(const FlatConstants& k, const ClearanceField& field, double radius_m,
                                std::span<const Chain> stops, BrakingPick pick) {
  const Chain* best = nullptr;
  double best_clearance_m = 0.0;
  for (const Chain& stop : stops) {
    const CollisionReport report = check_collision(field, stop, k, radius_m);
    if (!report.collision_free || (best && report.min_clearance_m <= best_clearance_m)) continue;
    best = &stop, best_clearance_m = report.min_clearance_m;
    if (pick == BrakingPick::kFirst) break;
  }
  if (!best) return {};
  return {SolveStatus::kOk, *best, true};
}

/// The first stop that keeps the footprint `radius_m` clear of the map: the normal straight stop, the
/// emergency one, else one swerving to a point beside the shortest straight stop's end (on the nearest
/// ring that has one, the quickest). kOk only when it clears.
StopCandidate clear_stop(const FlatConstants& k, const ClearanceField& field, double radius_m,
                         const PlanarState& measured, const StraightStops& straight, double emergency_lean_limit_rad) {
  auto clear = [&](const PlanarSegment& segment) {
    return check_collision(field, Chain{{segment}, 0.0}, k, radius_m).collision_free;
  };
  for (const StoppingTrajectory* s : {&straight.normal, &straight.emergency}) {
    if (s->status == SolveStatus::kOk && clear(s->segment)) return as_checked(*s);
  }
  const StoppingTrajectory& shortest = straight.shortest();
  if (shortest.status != SolveStatus::kOk) return {};
  // Straight ahead hits something: swerve, stopping at a point beside the straight stop's end.
  const double end = shortest.segment.duration_s();
  const auto [ex, ey] = segment_state(k, shortest.segment, end);
  const Keyframe from = keyframe_at_state(0.0, measured);
  for (double ring_m : {0.4, 0.8, 1.2}) {
    StoppingTrajectory best;
    for (int i = 0; i < 16; ++i) {
      const double a = M_PI / 8 * i;
      const Keyframe to =
          keyframe_at_state(0.0, at_rest({ex.x_m + ring_m * std::cos(a), ey.x_m + ring_m * std::sin(a)}));
      const StretchResult r = stretch_to_lean_limit(k, planar_problem(from, to), end, emergency_lean_limit_rad);
      if (r.status != SolveStatus::kOk || !clear(r.segment)) continue;
      if (best.status != SolveStatus::kOk || r.segment.duration_s() < best.segment.duration_s()) {
        best = {SolveStatus::kOk, r.segment, emergency_lean_limit_rad, true};
      }
    }
    if (best.status == SolveStatus::kOk) return as_checked(best);
  }
  return {};
}

/// The first braking stop that keeps the map's footprint clear: straight back first (the gentlest
/// that clears), turned off it, swerving, only when that touches. Every stop solved on the way is
/// left in `braking` for the bare footprint's pass.
StopCandidate first_clear_braking_stop(const FlatConstants& k, const PlanningMap& map, const PlanarState& measured,
                                       double emergency_lean_limit_rad, std::vector<Chain>& braking) {
  ChainSolver solver;  // one workspace for every braking stop
  for (const BrakingTurn& turn : kBrakingTurns) {
    const std::size_t first = braking.size();
    add_braking_stops(k, measured, emergency_lean_limit_rad, turn, solver, braking);
    const StopCandidate stop = pick_braking_stop(k, map.field(), map.footprint_radius_m(),
                                                 std::span(braking).subspan(first), BrakingPick::kFirst);
    if (stop.status == SolveStatus::kOk) return stop;
  }
  return {};
}

StopCandidate best_stop(const FlatConstants& k, const PlanningMap& map, const PlanarState& measured,
                        double lean_limit_rad, double emergency_lean_limit_rad, double bare_footprint_radius_m) {
  const StraightStops straight = straight_stops(k, measured, lean_limit_rad, emergency_lean_limit_rad);
  StopCandidate stop =
      clear_stop(k, map.field(), map.footprint_radius_m(), measured, straight, emergency_lean_limit_rad);
  if (stop.status == SolveStatus::kOk) return stop;
  std::vector<Chain> braking;
  stop = first_clear_braking_stop(k, map, measured, emergency_lean_limit_rad, braking);
  if (stop.status == SolveStatus::kOk) return stop;
  // Nothing keeps the map's margin: a stop that only keeps the bare footprint clear is still no contact.
  if (bare_footprint_radius_m > 0.0 && bare_footprint_radius_m < map.footprint_radius_m()) {
    stop = clear_stop(k, map.field(), bare_footprint_radius_m, measured, straight, emergency_lean_limit_rad);
    if (stop.status == SolveStatus::kOk) return stop;
    stop = pick_braking_stop(k, map.field(), bare_footprint_radius_m, braking, BrakingPick::kClearest);
    if (stop.status == SolveStatus::kOk) return stop;
  }
  // Nothing clear: the straight stop, the shortest.
  if (straight.shortest().status == SolveStatus::kOk) return as_checked(straight.shortest());
  // Not even the emergency limit can be met (a violent push: the lean is already running away). Best
  // effort: of a few fixed durations, the stop with the least lean.
  StoppingTrajectory best;
  double best_lean = std::numeric_limits<double>::infinity();
  for (double duration_s : {1.0, 1.5, 2.0, 3.0, 4.0}) {
    StoppingTrajectory s =
        stopping_trajectory(k, measured, emergency_lean_limit_rad, emergency_lean_limit_rad, duration_s);
    if (s.status != SolveStatus::kOk) continue;
    const double lean =
        max_combined_lean_rad(s.segment, k.gravity_mps2) + (collision_free(k, map, s.segment) ? 0.0 : 10.0);
    if (lean < best_lean) best_lean = lean, best = s, best.emergency = true;
  }
  return as_checked(best);
}

}  // namespace

CheckedStop map_checked_stop(const FlatConstants& k, const PlanningMap& map, const PlanarState& measured,
                             const Limits& limits, double bare_footprint_radius_m) {
  if (!finite(measured)) return {RecoveryStatus::kInvalidState, {}, false};
  const StopCandidate stop = best_stop(k, map, measured, limits.normal.lean_limit_rad, limits.emergency_plan_lean_rad(),
                                       bare_footprint_radius_m);
  if (stop.status != SolveStatus::kOk) return {RecoveryStatus::kNoSafeStop, {}, false};
  return {RecoveryStatus::kOk, stop.chain, stop.emergency};
}

bool within_limits(const PlanarState& state, const ChainLimits& limits, double fraction) {
  const double speed = std::hypot(state.x.v_mps, state.y.v_mps), lean = std::hypot(state.x.lean_rad, state.y.lean_rad);
  return (!limits.limits_speed() || speed <= fraction * limits.speed_limit_mps) &&
         lean <= fraction * limits.lean_limit_rad;
}

namespace {

/// One segment from `state` to steady, upright motion along its own heading at `fraction` of the
/// speed limit (or its own speed, when slower), its end position free: the shortest within the
/// normal lean limit, else within the emergency one.
std::optional<BrakingPrefix> slow_down(const FlatConstants& k, const PlanningMap& map, const PlanarState& state,
                                       const ChainLimits& limits, double emergency_lean_limit_rad, double fraction) {
  const double speed = std::hypot(state.x.v_mps, state.y.v_mps);
  const double target = limits.limits_speed() ? std::min(speed, fraction * limits.speed_limit_mps) : speed;
  const double scale = speed > 1e-9 ? target / speed : 0.0;
  const KeyframeAxis x_end{std::nullopt, state.x.v_mps * scale, 0.0, 0.0, 0.0},
      y_end{std::nullopt, state.y.v_mps * scale, 0.0, 0.0, 0.0};
  const PlanarProblem problem = planar_problem(keyframe_at_state(0.0, state), Keyframe{1.0, {x_end, y_end}});
  for (const double limit : {limits.lean_limit_rad, emergency_lean_limit_rad}) {
    const StretchResult r = stretch_to_lean_limit(k, problem, 0.3, limit);
    if (r.status == SolveStatus::kLeanLimitUnreachable) continue;
    if (r.status != SolveStatus::kOk) return std::nullopt;
    BrakingPrefix prefix;
    prefix.chain.segments.push_back(r.segment);
    const CollisionReport check = check_collision(map.field(), prefix.chain, k, map.footprint_radius_m());
    if (!check.collision_free) return std::nullopt;
    prefix.end = segment_state(k, r.segment, r.segment.duration_s());
    prefix.emergency = limit != limits.lean_limit_rad;
    prefix.clearance_m = check.min_clearance_m;
    return prefix;
  }
  return std::nullopt;
}

/// The map-checked stop from `state`, cut exactly at the first instant (on a 10 ms grid) where the
/// robot is back within `fraction` of both limits.
std::optional<BrakingPrefix> cut_stop(const FlatConstants& k, const PlanningMap& map, const PlanarState& state,
                                      const ChainLimits& limits, double emergency_lean_limit_rad, double fraction) {
  constexpr double kStep_s = 0.01;
  const StopCandidate stop = best_stop(k, map, state, limits.lean_limit_rad, emergency_lean_limit_rad, 0.0);
  if (stop.status != SolveStatus::kOk) return std::nullopt;
  BrakingPrefix prefix;
  prefix.emergency = stop.emergency;
  for (const PlanarSegment& segment : stop.chain.segments) {
    for (double t = kStep_s; t < segment.duration_s() + 0.5 * kStep_s; t += kStep_s) {
      const double cut = std::min(t, segment.duration_s());
      const PlanarState at = segment_state(k, segment, cut);
      if (!within_limits(at, limits, fraction)) continue;
      prefix.chain.segments.push_back(cut < segment.duration_s() ? truncated(segment, cut) : segment);
      prefix.end = at;
      // Map-checked as a whole stop, but the last resort may not be clear: the prefix must be.
      const CollisionReport check = check_collision(map.field(), prefix.chain, k, map.footprint_radius_m());
      if (!check.collision_free) return std::nullopt;
      prefix.clearance_m = check.min_clearance_m;
      return prefix;
    }
    prefix.chain.segments.push_back(segment);
  }
  return std::nullopt;
}

}  // namespace

std::optional<BrakingPrefix> brake_into_limits(const FlatConstants& k, const PlanningMap& map, const PlanarState& state,
                                               const Limits& limits) {
  constexpr double kInside = 0.9;
  if (!finite(state)) return std::nullopt;
  const double emergency_rad = limits.emergency_plan_lean_rad();
  if (auto slowed = slow_down(k, map, state, limits.normal, emergency_rad, kInside)) return slowed;
  return cut_stop(k, map, state, limits.normal, emergency_rad, kInside);
}

PlanResult after_braking(const FlatConstants& k, const BrakingPrefix& prefix, PlanResult onward) {
  if (onward.status != PlanStatus::kOk) return onward;
  auto& segments = onward.chain.segments;
  segments.insert(segments.begin(), prefix.chain.segments.begin(), prefix.chain.segments.end());
  const PlanarState start = segment_state(k, prefix.chain.segments.front(), 0.0);
  onward.keyframes_m.insert(onward.keyframes_m.begin(), {start.x.x_m, start.y.x_m});
  onward.min_clearance_m = std::min(onward.min_clearance_m, prefix.clearance_m);
  onward.braking_s = prefix.chain.duration_s();
  return onward;
}

}  // namespace flatnav
