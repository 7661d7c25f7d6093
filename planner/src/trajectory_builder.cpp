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

constexpr int kRefineRounds = 6;    // smoothing attempts: keyframes added where the chain touches, then pins
constexpr int kInsertRounds = 4;    // an interval is halved at most this often (then its ends are pinned)
constexpr int kGentlerLeans = 4;    // a rest-to-rest segment that touches retries at 1/2, 1/4, ... of the lean
constexpr double kSlowest_mps = 0.3;  // no interval's own speed limit is lower (the lattice's slowest speed, and the pinned one)
constexpr double kNearEnds_m = 0.6;   // waypoints this near the start or the goal are left out: the exact ends
                                      // are what matters there, and a lattice cell's offset would make a zig-zag
constexpr double kMinSpacing_m = 0.25;  // keyframe division never makes pieces shorter (a segment count bound)
constexpr double kDenseRoom_m = 0.15;  // intervals are divided only where their straight line has this much room

Keyframe position_keyframe(const std::array<double, 2>& p) {
  return {0.0, {KeyframeAxis{p[0], std::nullopt, std::nullopt, std::nullopt, std::nullopt},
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
  std::vector<Pin> pins;                    // per keyframe (ends unused)
  std::vector<Interval> intervals;
  bool follows_fallback = false;            // the fallback has one segment per keyframe interval
  std::vector<double> durations;            // the last round's timing, where the next one starts
  std::vector<double> speed_caps;           // per interval: its own speed limit (infinity: none)
};

/// Where the fallback's motion is at the parameter u (segment floor(u), at the fraction u - floor(u)
/// of its time), pinned upright at its velocity there (its full state would hold the chain to the
/// fallback only at the fallback's own durations, which the timing does not keep).
Pin fallback_point(const FlatConstants& k, const Chain& fallback, double u) {
  const std::size_t index = std::min(static_cast<std::size_t>(u), fallback.segments.size() - 1);
  const PlanarSegment& seg = fallback.segments[index];
  const double t = std::min(1.0, u - index) * seg.duration_s();
  const AxisState x = from_flat(k, seg.x.jet(t)), y = from_flat(k, seg.y.jet(t));
  return upright_pin({x.x_m, y.x_m}, {x.v_mps, y.v_mps});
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

/// The waypoints the chain starts from: none within kNearEnds_m of the ends.
std::vector<std::size_t> kept_waypoints(const TrajectoryBuildRequest& request) {
  const std::array<double, 2> start{request.start.x.x_m, request.start.y.x_m};
  auto near = [](const std::array<double, 2>& a, const std::array<double, 2>& b) {
    return std::hypot(a[0] - b[0], a[1] - b[1]) < kNearEnds_m;
  };
  std::vector<std::size_t> kept;
  for (std::size_t j = 0; j < request.waypoints.size(); ++j) {
    const std::array<double, 2>& p = request.waypoints[j].position_m;
    if (!near(p, start) && !near(p, request.goal_m)) kept.push_back(j);
  }
  return kept;
}

/// Appends the keyframe with its pin and the interval that ends there (at the fallback parameter u1),
/// first dividing the stretch from the last keyframe into pieces of at most the request's keyframe
/// spacing where its straight line has room: a chain needs keyframes that close to cruise (one long
/// nonic is a slow bell of speed). The pieces' ends are on the fallback's motion when the interval
/// follows one segment of it, else on the straight line.
void append_keyframe(const FlatConstants& k, const PlanningMap& map, const TrajectoryBuildRequest& request,
                     const Chain* fallback, SmoothingState& state, Keyframe keyframe, const Pin& pin, double u1) {
  const std::array<double, 2> from{*state.keyframes.back().axes[0].x_m, *state.keyframes.back().axes[1].x_m};
  const std::array<double, 2> to{*keyframe.axes[0].x_m, *keyframe.axes[1].x_m};
  const std::array<double, 2> from_v{state.pins.back()[0].v_mps, state.pins.back()[1].v_mps};
  const double u0 = state.intervals.empty() ? 0.0 : state.intervals.back().u1;
  const double length = std::hypot(to[0] - from[0], to[1] - from[1]);
  const double spacing = request.keyframe_spacing_m > 0.0 ? std::max(request.keyframe_spacing_m, kMinSpacing_m) : 0.0;
  const bool open = spacing > 0.0 && length > spacing && line_keeps_clearance(map.field(), from, to, map.footprint_radius_m() + kDenseRoom_m);
  const int pieces = open ? static_cast<int>(std::ceil(length / spacing - 1e-9)) : 1;
  double u = u0;
  for (int i = 1; i < pieces; ++i) {
    const double f = double(i) / pieces, next_u = u0 + f * (u1 - u0);
    const Pin at = fallback && u1 - u0 <= 1.0
                       ? fallback_point(k, *fallback, next_u)
                       : upright_pin({from[0] + f * (to[0] - from[0]), from[1] + f * (to[1] - from[1])},
                                     {from_v[0] + f * (pin[0].v_mps - from_v[0]), from_v[1] + f * (pin[1].v_mps - from_v[1])});
    state.keyframes.push_back(position_keyframe(position_of(at)));
    state.pins.push_back(at);
    state.intervals.push_back({u, next_u});
    u = next_u;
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
  for (std::size_t j : kept_waypoints(request)) {
    const WaypointHint& w = request.waypoints[j];
    append_keyframe(k, map, request, fallback, state, position_keyframe(w.position_m), upright_pin(w.position_m, w.pin_velocity_mps), double(j + 1));
  }
  append_keyframe(k, map, request, fallback, state, steady_keyframe(request.goal_m, request.goal_velocity_mps),
                  upright_pin(request.goal_m, request.goal_velocity_mps), double(request.waypoints.size() + 1));
  state.speed_caps.assign(state.intervals.size(), std::numeric_limits<double>::infinity());
  return state;
}

}  // namespace

Keyframe steady_keyframe(const std::array<double, 2>& p, const std::array<double, 2>& v) {
  return {0.0, {KeyframeAxis{p[0], v[0], 0.0, 0.0, 0.0}, KeyframeAxis{p[1], v[1], 0.0, 0.0, 0.0}}};
}

TrajectoryBuild build_trajectory(const FlatConstants& k, const PlanningMap& map,
                                 const TrajectoryBuildRequest& request) {
  TrajectoryBuild out;
  const ClearanceField& field = map.field();
  const double radius = map.footprint_radius_m();
  if (request.smooth) {
    SmoothingState state = initial_state(k, map, request);
    std::vector<int> refinements(state.intervals.size(), 0);  // per interval: how often it was fixed
    for (int round = 0; round < kRefineRounds; ++round) {
      // The first round always runs (an anytime search spends its budget up to the deadline, and its
      // plan must still be smoothed); later ones only before the deadline.
      if (round > 0 && request.deadline && std::chrono::steady_clock::now() > *request.deadline) break;
      AutoTimingOptions timing;
      timing.limits = request.limits;
      // The first round starts from the optimizer's own speed profile (the search's segments return
      // upright at every keyframe, so their timing is slower than the chain needs); later rounds
      // start from the round before.
      if (round > 0) timing.initial_durations_s = state.durations;
      if (request.braking_decel_mps2 > 0.0) timing.segment_speed_limits_mps = state.speed_caps;
      const AutoTimingResult smooth = auto_time_chain(k, state.keyframes, timing);
      if (smooth.status != SolveStatus::kOk) break;
      // Every interval that touches is fixed in this round, not only the first; one that passes an
      // obstacle nearer than its braking distance gets a speed limit of its own.
      std::vector<std::size_t> touching;
      bool too_fast = false;
      double least = std::numeric_limits<double>::infinity();
      for (std::size_t i = 0; i < smooth.solution.chain.segments.size(); ++i) {
        const PlanarSegment& segment = smooth.solution.chain.segments[i];
        const CollisionReport check = check_collision(field, Chain{{segment}, 0.0}, k, radius);
        least = std::min(least, check.min_clearance_m);
        if (!check.collision_free) {
          touching.push_back(i);
        } else if (request.braking_decel_mps2 > 0.0) {
          // Slower than the slowest cap is slow enough: a narrow door is taken at that speed.
          const double speed = max_speed_mps(segment, k), room = std::max(0.0, check.min_clearance_m);
          const double allowed = std::max(kSlowest_mps, std::sqrt(2.0 * request.braking_decel_mps2 * room));
          if (speed > allowed * (1.0 + 1e-6)) {
            state.speed_caps[i] = std::min(state.speed_caps[i], std::max(kSlowest_mps, 0.97 * allowed));
            too_fast = true;
          }
        }
      }
      if (touching.empty() && !too_fast) {
        out.status = PlanStatus::kOk;
        out.smoothed = true;
        out.chain = smooth.solution.chain;
        out.min_clearance_m = least;
        break;
      }
      state.durations = smooth.durations_s;
      // From the last to the first, so that the earlier intervals keep their index.
      for (auto it = touching.rbegin(); it != touching.rend(); ++it) {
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
  }
  if (out.status != PlanStatus::kOk && request.fallback) {
    const CollisionReport check = check_collision(field, *request.fallback, k, radius);
    if (check.collision_free) {  // the search's segments kept their braking distance already
      out.status = PlanStatus::kOk;
      out.chain = *request.fallback;
      out.min_clearance_m = check.min_clearance_m;
    }
  }
  out.chain.start_time_s = 0.0;
  return out;
}

std::optional<Chain> rest_to_rest_chain(const FlatConstants& k, const ChainLimits& limits, const PlanarState& start,
                                        const std::vector<std::array<double, 2>>& vertices,
                                        const std::array<double, 2>& goal_velocity_mps, const PlanningMap* map) {
  Chain chain;
  PlanarState from = start;
  for (std::size_t i = 1; i < vertices.size(); ++i) {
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
