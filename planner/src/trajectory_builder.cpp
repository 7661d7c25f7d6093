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

Keyframe position_keyframe(const std::array<double, 2>& p) {
  return {0.0, {KeyframeAxis{p[0], std::nullopt, std::nullopt, std::nullopt, std::nullopt},
                KeyframeAxis{p[1], std::nullopt, std::nullopt, std::nullopt, std::nullopt}}};
}

/// One interval of the chain being smoothed: the stretch of the fallback it follows, as a parameter u
/// over the fallback's segments (segment floor(u), at the fraction u - floor(u) of its time).
struct Interval {
  double u0 = 0.0, u1 = 1.0;
};

/// The working set of keyframes, with the pin velocity of each interior one and what each interval follows.
struct SmoothingState {
  std::vector<Keyframe> keyframes;
  std::vector<std::array<double, 2>> pins;  // per keyframe (ends unused)
  std::vector<Interval> intervals;
  bool follows_fallback = false;            // the fallback has one segment per keyframe interval
  std::vector<double> durations;            // the last round's timing, where the next one starts
  std::vector<double> speed_caps;           // per interval: its own speed limit (infinity: none)
};

/// Adds a position keyframe in the middle of the interval, where the fallback's motion was then.
bool insert_midpoint(const FlatConstants& k, const Chain& fallback, std::size_t interval, SmoothingState& state) {
  const Interval span = state.intervals[interval];
  if (!state.follows_fallback) return false;
  const double u = 0.5 * (span.u0 + span.u1);
  const std::size_t index = std::min(static_cast<std::size_t>(u), fallback.segments.size() - 1);
  const PlanarSegment& seg = fallback.segments[index];
  const double t = (u - index) * seg.duration_s();
  const std::array<double, 2> p{from_flat(k, seg.x.jet(t)).x_m, from_flat(k, seg.y.jet(t)).x_m};
  const std::array<double, 2> v{from_flat(k, seg.x.jet(t)).v_mps, from_flat(k, seg.y.jet(t)).v_mps};
  state.keyframes.insert(state.keyframes.begin() + interval + 1, position_keyframe(p));
  state.pins.insert(state.pins.begin() + interval + 1, v);
  state.intervals[interval].u1 = u;
  state.intervals.insert(state.intervals.begin() + interval + 1, Interval{u, span.u1});
  const double half = 0.5 * state.durations[interval];
  state.durations[interval] = half;
  state.durations.insert(state.durations.begin() + interval + 1, half);
  state.speed_caps.insert(state.speed_caps.begin() + interval + 1, state.speed_caps[interval]);
  return true;
}

/// Pins keyframes j and j + 1 (the ends of the interval that touched) to their hint velocities, upright.
void pin_around(SmoothingState& state, std::size_t interval) {
  for (std::size_t j = interval; j <= std::min(interval + 1, state.keyframes.size() - 2); ++j) {
    if (j == 0) continue;  // the measured start is fixed already
    for (int axis = 0; axis < 2; ++axis) {
      KeyframeAxis& a = state.keyframes[j].axes[axis];
      a.v_mps = state.pins[j][axis];
      a.lean_rad = a.lean_rate_radps = a.lean_accel_radps2 = 0.0;
    }
  }
}

SmoothingState initial_state(const TrajectoryBuildRequest& request) {
  SmoothingState state;
  const std::array<double, 2> start{request.start_x.x_m, request.start_y.x_m};
  state.keyframes.push_back(keyframe_at_state(0.0, request.start_x, request.start_y));
  state.pins.push_back({request.start_x.v_mps, request.start_y.v_mps});
  const bool aligned = request.fallback && request.fallback->segments.size() == request.waypoints.size() + 1;
  auto near = [](const std::array<double, 2>& a, const std::array<double, 2>& b) {
    return std::hypot(a[0] - b[0], a[1] - b[1]) < kNearEnds_m;
  };
  double u0 = 0.0;
  for (std::size_t j = 0; j < request.waypoints.size(); ++j) {
    const WaypointHint& w = request.waypoints[j];
    if (near(w.position_m, start) || near(w.position_m, request.goal_m)) continue;
    state.keyframes.push_back(position_keyframe(w.position_m));
    state.pins.push_back(w.pin_velocity_mps);
    state.intervals.push_back({u0, double(j + 1)});
    u0 = double(j + 1);
  }
  state.keyframes.push_back(steady_keyframe(request.goal_m, request.goal_velocity_mps));
  state.pins.push_back(request.goal_velocity_mps);
  state.intervals.push_back({u0, double(request.waypoints.size() + 1)});
  state.follows_fallback = aligned;
  state.speed_caps.assign(state.intervals.size(), std::numeric_limits<double>::infinity());
  return state;
}

}  // namespace

Keyframe steady_keyframe(const std::array<double, 2>& p, const std::array<double, 2>& v) {
  return {0.0, {KeyframeAxis{p[0], v[0], 0.0, 0.0, 0.0}, KeyframeAxis{p[1], v[1], 0.0, 0.0, 0.0}}};
}

TrajectoryBuild build_trajectory(const FlatConstants& k, const ClearanceField& field,
                                 const TrajectoryBuildRequest& request) {
  TrajectoryBuild out;
  const double radius = request.footprint_radius_m;
  if (request.smooth) {
    SmoothingState state = initial_state(request);
    std::vector<int> refinements(state.intervals.size(), 0);  // per interval: how often it was fixed
    for (int round = 0; round < kRefineRounds; ++round) {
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
        out.ok = out.smoothed = true;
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
  if (!out.ok && request.fallback) {
    const CollisionReport check = check_collision(field, *request.fallback, k, radius);
    if (check.collision_free) {  // the search's segments kept their braking distance already
      out.ok = true;
      out.chain = *request.fallback;
      out.min_clearance_m = check.min_clearance_m;
    }
  }
  out.chain.start_time_s = 0.0;
  return out;
}

std::optional<Chain> rest_to_rest_chain(const FlatConstants& k, const ChainLimits& limits, const AxisState& sx,
                                        const AxisState& sy, const std::vector<std::array<double, 2>>& vertices,
                                        const std::array<double, 2>& goal_velocity_mps, const ClearanceField* field,
                                        double footprint_radius_m) {
  Chain chain;
  AxisState from_x = sx, from_y = sy;
  for (std::size_t i = 1; i < vertices.size(); ++i) {
    const bool last = i + 1 == vertices.size();
    const std::array<double, 2> to_v = last ? goal_velocity_mps : std::array<double, 2>{0.0, 0.0};
    const double distance = std::hypot(vertices[i][0] - from_x.x_m, vertices[i][1] - from_y.x_m);
    std::optional<PlanarSegment> made;
    double lean = limits.lean_limit_rad;
    for (int attempt = 0; attempt <= (field ? kGentlerLeans : 0) && !made; ++attempt, lean *= 0.5) {
      const Regenerated r = shortest_primitive(k, from_x, from_y, vertices[i], to_v, lean, limits.speed_limit_mps,
                                               std::max(1.0, 2.0 * distance / limits.speed_limit_mps));
      if (r.status != SolveStatus::kOk) continue;
      if (field && !check_collision(*field, Chain{{r.segment}, 0.0}, k, footprint_radius_m).collision_free) continue;
      made = r.segment;
    }
    if (!made) return std::nullopt;
    chain.segments.push_back(*made);
    from_x = {vertices[i][0], to_v[0], 0, 0, 0};
    from_y = {vertices[i][1], to_v[1], 0, 0, 0};
  }
  if (chain.segments.empty()) chain.segments.push_back(PlanarSegment{});
  return chain;
}

}  // namespace flatnav
