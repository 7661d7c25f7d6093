#include "flatnav/planner/trajectory_builder.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "flatnav/maps/collision.hpp"
#include "flatnav/primitives/auto_timing.hpp"
#include "flatnav/primitives/keyframe.hpp"
#include "flatnav/primitives/lattice.hpp"
#include "flatnav/primitives/trajectory_sampling.hpp"

namespace flatnav {
namespace {

constexpr int kRefineRounds = 6;  // smoothing attempts: keyframes added where the chain touches, then pins
constexpr int kSpeedRounds = 6;   // and rounds that only lower speed caps (a clear chain, too fast beside
                                  // an obstacle): they change no keyframe, so they count apart
constexpr int kEndContactRounds =
    3;                            // rounds the first (last) interval touched before the search's end segment is kept
constexpr int kEndStrips = 2;     // at most this many of the search's end segments are kept as they are
constexpr int kInsertRounds = 4;  // an interval is halved at most this often (then its ends are pinned)
constexpr int kGentlerLeans = 4;  // a rest-to-rest segment that touches retries at 1/2, 1/4, ... of the lean
constexpr double kSlowest_mps =
    0.3;  // no interval's own speed limit is lower (the lattice's slowest speed, and the pinned one)
constexpr double kNearEnds_m = 0.6;     // waypoints this near the start or the goal are left out: the exact ends
                                        // are what matters there, and a lattice cell's offset would make a zig-zag
constexpr double kMinSpacing_m = 0.25;  // keyframe division never makes pieces shorter (a segment count bound)
constexpr double kDenseRoom_m = 0.15;   // intervals are divided only where their straight line has this much room
constexpr double kLineRoom_m =
    0.02;  // dividing keyframes go on the straight line where it keeps this much more than the footprint
constexpr double kPullRoom_m = kDenseRoom_m;  // a waypoint is skipped where the line past it keeps this much more than
                                              // the footprint: as much as division asks, so a pulled line is divided
constexpr double kMaxPull_m = 8.0;            // and is no longer than this
constexpr double kRampRoom_m = 0.2;  // ramp keyframes only where the line past the footprint has this much room
constexpr double kRamp_m[] = {0.15, 0.4, 0.75};  // ramp keyframes: distances from an end at rest
constexpr double kRestSpeed_mps = 1e-6;          // an end this slow is at rest

Keyframe position_keyframe(const std::array<double, 2>& p) {
  return {0.0,
          {KeyframeAxis{p[0], std::nullopt, std::nullopt, std::nullopt, std::nullopt},
           KeyframeAxis{p[1], std::nullopt, std::nullopt, std::nullopt, std::nullopt}}};
}

/// One interval of the chain being smoothed: the stretch of the fallback it follows, as a parameter u
/// over the fallback's segments (segment floor(u), at the fraction u - floor(u) of its time).
struct Interval {
  double u0 = 0.0, u1 = 1.0;
};

/// The state a keyframe is pinned to where the smooth chain touches near it.
using Pin = PlanarState;

/// Pin of a waypoint hint: its velocity, upright.
Pin upright_pin(const std::array<double, 2>& position_m, const std::array<double, 2>& velocity_mps) {
  return {AxisState{position_m[0], velocity_mps[0], 0, 0, 0}, AxisState{position_m[1], velocity_mps[1], 0, 0, 0}};
}

/// The working set of keyframes, with the pin of each interior one and what each interval follows.
struct SmoothingState {
  std::vector<Keyframe> keyframes;
  std::vector<Pin> pins;  // per keyframe (ends unused)
  std::vector<Interval> intervals;
  bool follows_fallback = false;   // the fallback has one segment per keyframe interval
  std::vector<double> durations;   // the last round's timing, where the next one starts
  std::vector<double> speed_caps;  // per interval: its own speed limit (infinity: none)
};

/// Where the fallback's motion is at the parameter u (segment floor(u), at the fraction u - floor(u)
/// of its time), pinned upright at its velocity there (its full state would hold the chain to the
/// fallback only at the fallback's own durations, which the timing does not keep).
Pin fallback_point(const FlatConstants& k, const Chain& fallback, double u) {
  const std::size_t index = std::min(static_cast<std::size_t>(u), fallback.segments.size() - 1);
  const PlanarSegment& seg = fallback.segments[index];
  const PlanarState at = segment_state(k, seg, std::min(1.0, u - index) * seg.duration_s());
  return upright_pin({at.x.x_m, at.y.x_m}, {at.x.v_mps, at.y.v_mps});
}

std::array<double, 2> position_of(const Pin& pin) { return {pin[0].x_m, pin[1].x_m}; }

/// Adds a position keyframe in the middle of the interval, where the fallback's motion was then.
bool insert_midpoint(const FlatConstants& k, const Chain& fallback, std::size_t interval, SmoothingState& state) {
  const Interval span = state.intervals[interval];
  if (!state.follows_fallback) return false;
  const double u = 0.5 * (span.u0 + span.u1);
  const Pin at = fallback_point(k, fallback, u);
  state.keyframes.insert(state.keyframes.begin() + interval + 1, position_keyframe(position_of(at)));
  state.pins.insert(state.pins.begin() + interval + 1, at);
  state.intervals[interval].u1 = u;
  state.intervals.insert(state.intervals.begin() + interval + 1, Interval{u, span.u1});
  const double half = 0.5 * state.durations[interval];
  state.durations[interval] = half;
  state.durations.insert(state.durations.begin() + interval + 1, half);
  state.speed_caps.insert(state.speed_caps.begin() + interval + 1, state.speed_caps[interval]);
  return true;
}

/// Pins keyframes j and j + 1 (the ends of the interval that touched) to their pins' states.
void pin_around(SmoothingState& state, std::size_t interval) {
  for (std::size_t j = interval; j <= std::min(interval + 1, state.keyframes.size() - 2); ++j) {
    if (j == 0) continue;  // the measured start is fixed already
    for (int axis = 0; axis < 2; ++axis) {
      KeyframeAxis& a = state.keyframes[j].axes[axis];
      const AxisState& pin = state.pins[j][axis];
      a.v_mps = pin.v_mps;
      a.lean_rad = pin.lean_rad, a.lean_rate_radps = pin.lean_rate_radps, a.lean_accel_radps2 = pin.lean_accel_radps2;
    }
  }
}

/// The waypoints the chain starts from: none within kNearEnds_m of the ends, and, when the request
/// pulls them, none that a straight line with room around it can skip (a lattice's keyframes zig-zag
/// about the straight line between its headings, which would make the plan longer than the path).
std::vector<std::size_t> kept_waypoints(const PlanningMap& map, const TrajectoryBuildRequest& request) {
  const std::array<double, 2> start{request.start.x.x_m, request.start.y.x_m};
  auto near = [](const std::array<double, 2>& a, const std::array<double, 2>& b) {
    return std::hypot(a[0] - b[0], a[1] - b[1]) < kNearEnds_m;
  };
  std::vector<std::size_t> kept;
  for (std::size_t j = 0; j < request.waypoints.size(); ++j) {
    const std::array<double, 2>& p = request.waypoints[j].position_m;
    if (!near(p, start) && !near(p, request.goal_m)) kept.push_back(j);
  }
  if (!request.pull_waypoints || request.keyframe_spacing_m <= 0.0) return kept;  // long lines need dividing
  const double room = map.footprint_radius_m() + kPullRoom_m;
  auto at = [&](std::size_t i) { return i < kept.size() ? request.waypoints[kept[i]].position_m : request.goal_m; };
  auto sight = [&](const std::array<double, 2>& a, const std::array<double, 2>& b) {
    return std::hypot(b[0] - a[0], b[1] - a[1]) <= kMaxPull_m && line_keeps_clearance(map.field(), a, b, room);
  };
  std::vector<std::size_t> pulled;
  std::array<double, 2> from = start;
  for (std::size_t i = 0; i < kept.size(); ++i) {
    if (request.deadline.passed()) return kept;  // the smoothing stops at once anyway
    if (sight(from, at(i + 1))) continue;        // waypoint i can go: the next one (or the goal) is in sight
    pulled.push_back(kept[i]);
    from = at(i);
  }
  return pulled;
}

/// At rest for the ramp keyframes: still (a start after a kept segment of the search is moving).
bool at_rest(const PlanarState& state) { return std::hypot(state.x.v_mps, state.y.v_mps) < kRestSpeed_mps; }

/// A keyframe dividing an interval: where on the fallback's parameter it is, and its pin.
struct Cut {
  double u = 0.0;
  Pin at;
};

/// The point of the fallback's segment [u0, u1] (one segment) whose projection on the direction from
/// `from` reaches `along_m` (bisection: a segment from rest first swings back a little, then goes).
Cut fallback_cut(const FlatConstants& k, const Chain& fallback, double u0, double u1, const std::array<double, 2>& from,
                 const std::array<double, 2>& direction, double along_m) {
  constexpr int kBisections = 30;  // u to a billionth of a segment
  double lo = u0, hi = u1;
  for (int i = 0; i < kBisections; ++i) {
    const double mid = 0.5 * (lo + hi);
    const std::array<double, 2> p = position_of(fallback_point(k, fallback, mid));
    const double along = (p[0] - from[0]) * direction[0] + (p[1] - from[1]) * direction[1];
    (along < along_m ? lo : hi) = mid;
  }
  const double u = 0.5 * (lo + hi);
  return {u, fallback_point(k, fallback, u)};
}

/// Distances (m) along an interval where it is divided: ramp keyframes near an end at rest (a chain
/// needs close keyframes there to lean to the limit at once, as a time-optimal start does: over 3.7 m
/// from rest to rest, 1.27 times the bound with them, 1.44 without), and between them pieces no
/// longer than `spacing_m` (0: none).
std::vector<double> division_distances(double length_m, bool ramp_at_from, bool ramp_at_to, double spacing_m) {
  // An interval with one ramping end may hold its ramp keyframes up to near its other end; one that
  // ramps at both ends shares its length. Either way the last piece keeps at least 0.1 m.
  const double reach = ramp_at_from && ramp_at_to ? 0.5 * length_m - 0.05 : length_m - 0.1;
  std::vector<double> cuts;
  for (double d : kRamp_m)
    if (ramp_at_from && d < reach) cuts.push_back(d);
  const double middle_from_m = cuts.empty() ? 0.0 : cuts.back();  // between the ramps
  std::vector<double> tail;
  for (double d : kRamp_m)
    if (ramp_at_to && d < reach) tail.push_back(length_m - d);
  const double middle_to_m = tail.empty() ? length_m : tail.back();
  const double middle_m = middle_to_m - middle_from_m;
  if (spacing_m > 0.0 && middle_m > spacing_m) {
    const int pieces = static_cast<int>(std::ceil(middle_m / spacing_m - 1e-9));
    for (int i = 1; i < pieces; ++i) cuts.push_back(middle_from_m + middle_m * i / pieces);
  }
  cuts.insert(cuts.end(), tail.rbegin(), tail.rend());
  return cuts;
}

/// Appends the keyframe with its pin and the interval that ends there (at the fallback parameter u1),
/// first dividing the stretch from the last keyframe (division_distances): a chain needs keyframes
/// that close to cruise (one long nonic is a slow bell of speed) and to start and stop briskly. Pieces
/// by spacing are made only where the straight line has room; the ramp keyframes always. They go on
/// the straight line where it is clear, else on the fallback's motion when the interval follows one
/// segment of it (else the straight line of keyframes that a line of sight joined).
void append_keyframe(const FlatConstants& k, const PlanningMap& map, const TrajectoryBuildRequest& request,
                     const Chain* fallback, SmoothingState& state, Keyframe keyframe, const Pin& pin, double u1,
                     bool ramp_at_to) {
  const std::array<double, 2> from{*state.keyframes.back().axes[0].x_m, *state.keyframes.back().axes[1].x_m};
  const std::array<double, 2> to{*keyframe.axes[0].x_m, *keyframe.axes[1].x_m};
  const std::array<double, 2> from_v{state.pins.back()[0].v_mps, state.pins.back()[1].v_mps};
  const double u0 = state.intervals.empty() ? 0.0 : state.intervals.back().u1;
  const double length = std::hypot(to[0] - from[0], to[1] - from[1]);
  const double spacing = request.keyframe_spacing_m > 0.0 ? std::max(request.keyframe_spacing_m, kMinSpacing_m) : 0.0;
  const bool open = spacing > 0.0 && length > spacing &&
                    line_keeps_clearance(map.field(), from, to, map.footprint_radius_m() + kDenseRoom_m);
  // A brisk start or stop swings the ball back about 9 cm at 5 degrees: only where it has room.
  const auto roomy = [&](const std::array<double, 2>& end, const std::array<double, 2>& other) {
    const double reach = std::min(1.0, kRamp_m[std::size(kRamp_m) - 1] / std::max(length, 1e-9));
    const std::array<double, 2> inside{end[0] + reach * (other[0] - end[0]), end[1] + reach * (other[1] - end[1])};
    return line_keeps_clearance(map.field(), end, inside, map.footprint_radius_m() + kRampRoom_m);
  };
  const bool ramp_at_from =
      state.keyframes.size() == 1 && request.ramp_keyframes && at_rest(request.start) && roomy(from, to);
  ramp_at_to = ramp_at_to && request.ramp_keyframes && roomy(to, from);
  // On the straight line where it is clear (the search's motion may overshoot an end and come back),
  // else on the search's motion when the interval follows one segment of it.
  const bool on_fallback = fallback && u1 - u0 <= 1.0 &&
                           !line_keeps_clearance(map.field(), from, to, map.footprint_radius_m() + kLineRoom_m);
  const std::array<double, 2> direction{length > 0 ? (to[0] - from[0]) / length : 0.0,
                                        length > 0 ? (to[1] - from[1]) / length : 0.0};
  double u = u0;
  for (double d : division_distances(length, ramp_at_from, ramp_at_to, open ? spacing : 0.0)) {
    const double f = d / length;
    const Cut cut = on_fallback ? fallback_cut(k, *fallback, u, u1, from, direction, d)
                                : Cut{u0 + f * (u1 - u0),
                                      upright_pin({from[0] + f * (to[0] - from[0]), from[1] + f * (to[1] - from[1])},
                                                  {from_v[0] + f * (pin[0].v_mps - from_v[0]),
                                                   from_v[1] + f * (pin[1].v_mps - from_v[1])})};
    state.keyframes.push_back(position_keyframe(position_of(cut.at)));
    state.pins.push_back(cut.at);
    state.intervals.push_back({u, cut.u});
    u = cut.u;
  }
  state.keyframes.push_back(keyframe);
  state.pins.push_back(pin);
  state.intervals.push_back({u, u1});
}

SmoothingState initial_state(const FlatConstants& k, const PlanningMap& map, const TrajectoryBuildRequest& request) {
  SmoothingState state;
  state.keyframes.push_back(keyframe_at_state(0.0, request.start));
  state.pins.push_back(request.start);
  state.follows_fallback = request.fallback && request.fallback->segments.size() == request.waypoints.size() + 1;
  const Chain* fallback = state.follows_fallback ? &*request.fallback : nullptr;
  for (std::size_t j : kept_waypoints(map, request)) {
    if (request.deadline.passed()) break;  // the smoothing stops at once anyway
    const WaypointHint& w = request.waypoints[j];
    append_keyframe(k, map, request, fallback, state, position_keyframe(w.position_m),
                    upright_pin(w.position_m, w.pin_velocity_mps), double(j + 1), /*ramp_at_to=*/false);
  }
  append_keyframe(k, map, request, fallback, state, steady_keyframe(request.goal_m, request.goal_velocity_mps),
                  upright_pin(request.goal_m, request.goal_velocity_mps), double(request.waypoints.size() + 1),
                  std::hypot(request.goal_velocity_mps[0], request.goal_velocity_mps[1]) < kRestSpeed_mps);
  state.speed_caps.assign(state.intervals.size(), std::numeric_limits<double>::infinity());
  return state;
}

/// Which ends of the chain kept touching while it was smoothed: the rounds in which an interval
/// reaching into the fallback's first (last) segment touched; and whether the rounds stopped there.
struct EndContacts {
  int start_rounds = 0, goal_rounds = 0;
  bool stopped_early = false;  ///< kEndContactRounds touching rounds in a row touched at one end only
};

/// The smoothing rounds of build_trajectory: the chain when one comes out collision-free. With
/// `may_stop_early`, the rounds stop once kEndContactRounds rounds in a row that touched touched
/// only beside one end (every touching interval reaching into the fallback's first segment, or
/// every one into its last; a round that touches nothing, a speed round, leaves the count): a start
/// beside a wall, where more keyframes seldom help and the caller keeps the search's end segment
/// instead. `timing_rounds` counts the chain timings.
std::optional<TrajectoryBuild> smooth_chain(const FlatConstants& k, const PlanningMap& map,
                                            const TrajectoryBuildRequest& request, bool may_stop_early,
                                            EndContacts& ends, int& timing_rounds) {
  ends = {};
  int start_only = 0, goal_only = 0;  // rounds in a row in which every touching interval was at that end
  const ClearanceField& field = map.field();
  const double radius = map.footprint_radius_m();
  const double last_segment = request.fallback ? double(request.fallback->segments.size()) - 1.0 : 0.0;
  SmoothingState state = initial_state(k, map, request);
  if (request.deadline.passed()) return std::nullopt;
  std::vector<int> refinements(state.intervals.size(), 0);  // per interval: how often it was fixed
  for (int round = 0, speed_rounds = 0; round < kRefineRounds + speed_rounds; ++round) {
    if (request.deadline.passed()) break;
    AutoTimingOptions timing;
    timing.limits = request.limits;
    timing.deadline = request.deadline;
    timing.relative_tolerance = request.timing_tolerance;
    timing.method = request.timing_method;
    // No segment slower than its limits require: the penalty leaves some, and its timing is shortened
    // to them; the SQP holds its samples at the limits itself, and shortening after it gains little
    // for what it costs.
    timing.shorten_to_limits = request.timing_method == TimingMethod::kPenalty;
    // The first round starts from the optimizer's own speed profile (the search's segments return
    // upright at every keyframe, so their timing is slower than the chain needs); later rounds
    // start from the round before.
    if (round > 0) timing.initial_durations_s = state.durations;
    if (request.braking_decel_mps2 > 0.0) timing.segment_speed_limits_mps = state.speed_caps;
    const AutoTimingResult smooth = auto_time_chain(k, state.keyframes, timing);
    ++timing_rounds;
    if (smooth.status != SolveStatus::kOk) break;
    // Every interval that touches is fixed in this round, not only the first; one that passes an
    // obstacle nearer than its braking distance gets a speed limit of its own. One still too fast
    // under its limit is reshaped as a touching one is: slowed between keyframes that keep their
    // neighbours' speeds, a long segment bows toward the obstacle, and a lower limit alone would
    // chase a room that shrinks round after round.
    std::vector<std::size_t> touching, reshaped;
    bool too_fast = false;
    double least = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < smooth.chain.segments.size(); ++i) {
      if (request.deadline.passed()) return std::nullopt;
      const PlanarSegment& segment = smooth.chain.segments[i];
      const CollisionReport check = check_collision(field, Chain{{segment}, 0.0}, k, radius);
      least = std::min(least, check.min_clearance_m);
      if (!check.collision_free) {
        touching.push_back(i);
      } else if (request.braking_decel_mps2 > 0.0) {
        // Slower than the slowest cap is slow enough: a narrow door is taken at that speed.
        const double speed = max_speed_mps(segment, k), room = std::max(0.0, check.min_clearance_m);
        const double allowed = std::max(kSlowest_mps, std::sqrt(2.0 * request.braking_decel_mps2 * room));
        if (speed > allowed * (1.0 + 1e-6)) {
          if (std::isfinite(state.speed_caps[i])) reshaped.push_back(i);
          state.speed_caps[i] = std::min(state.speed_caps[i], std::max(kSlowest_mps, 0.97 * allowed));
          too_fast = true;
        }
      }
    }
    if (touching.empty() && !too_fast) {
      TrajectoryBuild out;
      out.status = PlanStatus::kOk;
      out.smoothed = true;
      out.chain = smooth.chain;
      out.min_clearance_m = least;
      return out;
    }
    if (touching.empty() && speed_rounds < kSpeedRounds) ++speed_rounds;  // a speed round: not counted
    if (!touching.empty()) {
      if (state.intervals[touching.front()].u0 < 1.0) ++ends.start_rounds;
      if (state.intervals[touching.back()].u1 > last_segment) ++ends.goal_rounds;
      start_only = state.intervals[touching.back()].u0 < 1.0 ? start_only + 1 : 0;
      goal_only = state.intervals[touching.front()].u1 > last_segment ? goal_only + 1 : 0;
      if (may_stop_early && std::max(start_only, goal_only) >= kEndContactRounds) {
        ends.stopped_early = true;
        return std::nullopt;
      }
    }
    state.durations = smooth.durations_s;
    std::vector<std::size_t> fixed = touching;
    fixed.insert(fixed.end(), reshaped.begin(), reshaped.end());
    std::sort(fixed.begin(), fixed.end());
    // From the last to the first, so that the earlier intervals keep their index.
    for (auto it = fixed.rbegin(); it != fixed.rend(); ++it) {
      const std::size_t interval = *it;
      const bool add = refinements[interval] < kInsertRounds && request.fallback;
      if (add && insert_midpoint(k, *request.fallback, interval, state)) {
        const int times = ++refinements[interval];
        refinements.insert(refinements.begin() + interval + 1, times);
      } else {
        pin_around(state, interval);
      }
    }
  }
  return std::nullopt;
}

/// The request without the fallback's first segment: it starts where that segment ends.
TrajectoryBuildRequest without_first_segment(const FlatConstants& k, const TrajectoryBuildRequest& request) {
  TrajectoryBuildRequest rest = request;
  const PlanarSegment& first = request.fallback->segments.front();
  rest.start = segment_state(k, first, first.duration_s());
  rest.waypoints.erase(rest.waypoints.begin());
  rest.fallback->segments.erase(rest.fallback->segments.begin());
  return rest;
}

/// The request without the fallback's last segment: it ends (steady, as lattice states are) where
/// that segment starts.
TrajectoryBuildRequest without_last_segment(const FlatConstants& k, const TrajectoryBuildRequest& request) {
  TrajectoryBuildRequest rest = request;
  const PlanarState from = segment_state(k, request.fallback->segments.back(), 0.0);
  rest.goal_m = {from.x.x_m, from.y.x_m};
  rest.goal_velocity_mps = {from.x.v_mps, from.y.v_mps};
  rest.waypoints.pop_back();
  rest.fallback->segments.pop_back();
  return rest;
}

/// The search's first or last segment as it is, joined to the smooth chain of the rest.
TrajectoryBuild joined(const FlatConstants& k, const PlanningMap& map, const PlanarSegment& kept, TrajectoryBuild rest,
                       bool kept_first) {
  const CollisionReport check = check_collision(map.field(), Chain{{kept}, 0.0}, k, map.footprint_radius_m());
  if (!check.collision_free) return {};
  auto& segments = rest.chain.segments;
  segments.insert(kept_first ? segments.begin() : segments.end(), kept);
  rest.min_clearance_m = std::min(rest.min_clearance_m, check.min_clearance_m);
  return rest;
}

/// Smooths the request's keyframes; where the chain keeps touching beside a start or goal that has
/// little room (a start 0.26 m from a wall: a brisk start swings the ball back into it), the
/// search's own segment there is kept and the rest is smoothed. Where the rounds stopped early and
/// no end strip works, the rounds run again in full (repeating the first few: this is rare), and
/// then the strips their contacts call for that were not tried yet.
TrajectoryBuild smooth_with_ends(const FlatConstants& k, const PlanningMap& map, const TrajectoryBuildRequest& request,
                                 int end_strips_left, int& timing_rounds) {
  const bool follows = request.fallback && request.fallback->segments.size() == request.waypoints.size() + 1;
  const bool may_strip = end_strips_left > 0 && follows && !request.waypoints.empty();
  bool start_tried = false, goal_tried = false;
  // The search's first (last) segment kept and the rest smoothed, once, when that end touched often enough.
  const auto strip_end = [&](bool first, int contact_rounds, bool& tried) -> TrajectoryBuild {
    if (tried || contact_rounds < kEndContactRounds || request.deadline.passed()) return {};
    tried = true;
    const TrajectoryBuildRequest rest_request =
        first ? without_first_segment(k, request) : without_last_segment(k, request);
    TrajectoryBuild rest = smooth_with_ends(k, map, rest_request, end_strips_left - 1, timing_rounds);
    if (rest.status != PlanStatus::kOk) return {};
    const PlanarSegment& kept = first ? request.fallback->segments.front() : request.fallback->segments.back();
    return joined(k, map, kept, std::move(rest), first);
  };
  const auto strip = [&](const EndContacts& ends) {
    TrajectoryBuild out = strip_end(true, ends.start_rounds, start_tried);
    return out.status == PlanStatus::kOk ? out : strip_end(false, ends.goal_rounds, goal_tried);
  };
  EndContacts ends;
  if (auto out = smooth_chain(k, map, request, may_strip, ends, timing_rounds)) return *out;
  if (!may_strip || request.deadline.passed()) return {};
  if (TrajectoryBuild out = strip(ends); out.status == PlanStatus::kOk || !ends.stopped_early) return out;
  if (request.deadline.passed()) return {};
  if (auto out = smooth_chain(k, map, request, /*may_stop_early=*/false, ends, timing_rounds)) return *out;
  return strip(ends);
}

/// The fallback as the result, when it clears the map: as the search checked it, or checked here
/// segment by segment until the deadline.
TrajectoryBuild fallback_build(const FlatConstants& k, const PlanningMap& map, const TrajectoryBuildRequest& request) {
  TrajectoryBuild out;
  if (request.fallback_clearance_m) {
    out.status = PlanStatus::kOk;
    out.chain = *request.fallback;
    out.min_clearance_m = *request.fallback_clearance_m;
    return out;
  }
  double least = std::numeric_limits<double>::infinity();
  for (const PlanarSegment& segment : request.fallback->segments) {
    if (request.deadline.passed()) {
      out.status = PlanStatus::kBudgetExhausted;
      return out;
    }
    const CollisionReport check = check_collision(map.field(), Chain{{segment}, 0.0}, k, map.footprint_radius_m());
    if (!check.collision_free) return out;  // kSmoothingFailed
    least = std::min(least, check.min_clearance_m);
  }
  out.status = PlanStatus::kOk;  // the search's segments kept their braking distance already
  out.chain = *request.fallback;
  out.min_clearance_m = least;
  return out;
}

}  // namespace

Keyframe steady_keyframe(const std::array<double, 2>& p, const std::array<double, 2>& v) {
  return {0.0, {KeyframeAxis{p[0], v[0], 0.0, 0.0, 0.0}, KeyframeAxis{p[1], v[1], 0.0, 0.0, 0.0}}};
}

TrajectoryBuild build_trajectory(const FlatConstants& k, const PlanningMap& map,
                                 const TrajectoryBuildRequest& request) {
  TrajectoryBuild out;
  int timing_rounds = 0;
  if (request.smooth) out = smooth_with_ends(k, map, request, kEndStrips, timing_rounds);
  if (out.status != PlanStatus::kOk && request.fallback)
    out = fallback_build(k, map, request);
  else if (out.status != PlanStatus::kOk && request.deadline.passed())
    out.status = PlanStatus::kBudgetExhausted;
  out.chain.start_time_s = 0.0;
  out.timing_rounds = timing_rounds;
  return out;
}

std::optional<Chain> rest_to_rest_chain(const FlatConstants& k, const ChainLimits& limits, const PlanarState& start,
                                        const std::vector<std::array<double, 2>>& vertices,
                                        const std::array<double, 2>& goal_velocity_mps, const PlanningMap* map,
                                        const Deadline& deadline) {
  Chain chain;
  PlanarState from = start;
  for (std::size_t i = 1; i < vertices.size(); ++i) {
    if (deadline.passed()) return std::nullopt;
    const bool last = i + 1 == vertices.size();
    const std::array<double, 2> to_v = last ? goal_velocity_mps : std::array<double, 2>{0.0, 0.0};
    const double distance = std::hypot(vertices[i][0] - from.x.x_m, vertices[i][1] - from.y.x_m);
    std::optional<PlanarSegment> made;
    double lean = limits.lean_limit_rad;
    for (int attempt = 0; attempt <= (map ? kGentlerLeans : 0) && !made; ++attempt, lean *= 0.5) {
      const Regenerated r = shortest_primitive(k, from, vertices[i], to_v, lean, limits.speed_limit_mps,
                                               std::max(1.0, 2.0 * distance / limits.speed_limit_mps));
      if (r.status != SolveStatus::kOk) continue;
      if (map && !collision_free(k, *map, r.segment)) continue;
      made = r.segment;
    }
    if (!made) return std::nullopt;
    chain.segments.push_back(*made);
    from = {{vertices[i][0], to_v[0], 0, 0, 0}, {vertices[i][1], to_v[1], 0, 0, 0}};
  }
  if (chain.segments.empty()) chain.segments.push_back(PlanarSegment{});
  return chain;
}

}  // namespace flatnav
