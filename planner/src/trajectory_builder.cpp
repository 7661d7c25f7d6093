#include "flatnav/planner/trajectory_builder.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "flatnav/maps/collision.hpp"
#include "flatnav/primitives/auto_timing.hpp"
#include "flatnav/primitives/keyframe.hpp"
#include "flatnav/primitives/lattice.hpp"
#include "flatnav/primitives/trajectory_sampling.hpp"

namespace flatnav {
namespace {

constexpr int kRefineRounds = 6;    // smoothing attempts: keyframes added at contacts, then pins
constexpr int kInsertRounds = 4;    // of which at most this many add keyframes
constexpr int kGentlerLeans = 4;    // a rest-to-rest segment that touches retries at 1/2, 1/4, ... of the lean

Keyframe position_keyframe(const std::array<double, 2>& p) {
  return {0.0, {KeyframeAxis{p[0], std::nullopt, std::nullopt, std::nullopt, std::nullopt},
                KeyframeAxis{p[1], std::nullopt, std::nullopt, std::nullopt, std::nullopt}}};
}

/// One interval of the chain being smoothed: which fallback segment it follows, over which part of it.
struct Interval {
  int segment = -1;  // -1: no fallback segment to follow
  double s0 = 0.0, s1 = 1.0;
};

/// The working set of keyframes, with the pin velocity of each interior one and what each interval follows.
struct SmoothingState {
  std::vector<Keyframe> keyframes;
  std::vector<std::array<double, 2>> pins;  // per keyframe (ends unused)
  std::vector<Interval> intervals;
  std::vector<double> durations;            // where the optimizer starts; empty: its own profile
};

/// Adds a position keyframe in the middle of the interval, where the fallback's motion was then.
bool insert_midpoint(const FlatConstants& k, const Chain& fallback, std::size_t interval, SmoothingState& state) {
  const Interval span = state.intervals[interval];
  if (span.segment < 0) return false;
  const PlanarSegment& seg = fallback.segments[span.segment];
  const double s = 0.5 * (span.s0 + span.s1);
  const double t = s * seg.duration_s();
  const std::array<double, 2> p{from_flat(k, seg.x.jet(t)).x_m, from_flat(k, seg.y.jet(t)).x_m};
  const std::array<double, 2> v{from_flat(k, seg.x.jet(t)).v_mps, from_flat(k, seg.y.jet(t)).v_mps};
  state.keyframes.insert(state.keyframes.begin() + interval + 1, position_keyframe(p));
  state.pins.insert(state.pins.begin() + interval + 1, v);
  state.intervals[interval].s1 = s;
  state.intervals.insert(state.intervals.begin() + interval + 1, Interval{span.segment, s, span.s1});
  if (!state.durations.empty()) {
    const double half = 0.5 * state.durations[interval];
    state.durations[interval] = half;
    state.durations.insert(state.durations.begin() + interval + 1, half);
  }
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
  state.keyframes.push_back(keyframe_at_state(0.0, request.start_x, request.start_y));
  state.pins.push_back({request.start_x.v_mps, request.start_y.v_mps});
  for (const WaypointHint& w : request.waypoints) {
    state.keyframes.push_back(position_keyframe(w.position_m));
    state.pins.push_back(w.pin_velocity_mps);
  }
  state.keyframes.push_back(steady_keyframe(request.goal_m, request.goal_velocity_mps));
  state.pins.push_back(request.goal_velocity_mps);
  const std::size_t intervals = state.keyframes.size() - 1;
  const bool aligned = request.fallback && request.fallback->segments.size() == intervals;
  for (std::size_t i = 0; i < intervals; ++i) state.intervals.push_back({aligned ? static_cast<int>(i) : -1, 0.0, 1.0});
  if (aligned) {
    for (const PlanarSegment& s : request.fallback->segments) state.durations.push_back(s.duration_s());
  }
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
    int inserted = 0;
    for (int round = 0; round < kRefineRounds; ++round) {
      AutoTimingOptions timing;
      timing.limits = request.limits;
      if (!std::getenv("NOINIT")) timing.initial_durations_s = state.durations;
      const AutoTimingResult smooth = auto_time_chain(k, state.keyframes, timing);
      if (smooth.status != SolveStatus::kOk) break;
      const CollisionReport check = check_collision(field, smooth.solution.chain, k, radius);
      if (check.collision_free) {
        out.ok = out.smoothed = true;
        out.chain = smooth.solution.chain;
        out.min_clearance_m = check.min_clearance_m;
        break;
      }
      state.durations = smooth.durations_s;
      const std::vector<double> times = smooth.solution.chain.junction_times_s();
      const std::size_t interval = std::upper_bound(times.begin(), times.end(), check.first_contact_s) - times.begin() - 1;
      const bool added = inserted < kInsertRounds && request.fallback && insert_midpoint(k, *request.fallback, interval, state);
      if (added) {
        ++inserted;
      } else {
        pin_around(state, interval);
      }
    }
  }
  if (!out.ok && request.fallback) {
    const CollisionReport check = check_collision(field, *request.fallback, k, radius);
    if (check.collision_free) {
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
