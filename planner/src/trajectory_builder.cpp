#include "flatnav/planner/trajectory_builder.hpp"

#include <algorithm>

#include "flatnav/maps/collision.hpp"
#include "flatnav/primitives/auto_timing.hpp"
#include "flatnav/primitives/keyframe.hpp"

namespace flatnav {
namespace {

constexpr int kPinRounds = 4;

Keyframe position_keyframe(const std::array<double, 2>& p) {
  return {0.0, {KeyframeAxis{p[0], std::nullopt, std::nullopt, std::nullopt, std::nullopt},
                KeyframeAxis{p[1], std::nullopt, std::nullopt, std::nullopt, std::nullopt}}};
}

/// Pins keyframes j and j + 1 (the ends of the segment that touched) to their hint velocities.
void pin_around(std::vector<Keyframe>& keyframes, const std::vector<WaypointHint>& hints, std::size_t segment) {
  for (std::size_t j = segment; j <= std::min(segment + 1, keyframes.size() - 2); ++j) {
    if (j == 0) continue;  // the measured start is fixed already
    const WaypointHint& hint = hints[j - 1];
    for (int axis = 0; axis < 2; ++axis) {
      KeyframeAxis& a = keyframes[j].axes[axis];
      a.v_mps = hint.pin_velocity_mps[axis];
      a.lean_rad = a.lean_rate_radps = a.lean_accel_radps2 = 0.0;
    }
  }
}

}  // namespace

Keyframe steady_keyframe(const std::array<double, 2>& p, const std::array<double, 2>& v) {
  return {0.0, {KeyframeAxis{p[0], v[0], 0.0, 0.0, 0.0}, KeyframeAxis{p[1], v[1], 0.0, 0.0, 0.0}}};
}

TrajectoryBuild build_trajectory(const FlatConstants& k, const ClearanceField& field,
                                 const TrajectoryBuildRequest& request) {
  TrajectoryBuild out;
  const double radius = request.footprint_radius_m;
  if (request.fallback) {
    const CollisionReport check = check_collision(field, *request.fallback, k, radius);
    if (check.collision_free) {
      out.ok = true;
      out.chain = *request.fallback;
      out.min_clearance_m = check.min_clearance_m;
    }
  }
  if (request.smooth) {
    std::vector<Keyframe> keyframes{keyframe_at_state(0.0, request.start_x, request.start_y)};
    for (const WaypointHint& w : request.waypoints) keyframes.push_back(position_keyframe(w.position_m));
    keyframes.push_back(steady_keyframe(request.goal_m, request.goal_velocity_mps));
    const AutoTimingOptions timing{request.limits};
    for (int round = 0; round < kPinRounds; ++round) {
      const AutoTimingResult smooth = auto_time_chain(k, keyframes, timing);
      if (smooth.status != SolveStatus::kOk) break;
      const CollisionReport check = check_collision(field, smooth.solution.chain, k, radius);
      if (check.collision_free) {
        // Both are C4, within the limits and checked; auto-timing's limit enforcement can be
        // conservative, so the smooth chain is kept unless the fallback is faster.
        if (out.ok && out.chain.duration_s() <= smooth.solution.chain.duration_s()) break;
        out.ok = true;
        out.chain = smooth.solution.chain;
        out.min_clearance_m = check.min_clearance_m;
        out.smoothed = true;
        break;
      }
      const std::vector<double> times = smooth.solution.chain.junction_times_s();
      const std::size_t segment = std::upper_bound(times.begin(), times.end(), check.first_contact_s) - times.begin() - 1;
      pin_around(keyframes, request.waypoints, segment);
    }
  }
  out.chain.start_time_s = 0.0;
  return out;
}

}  // namespace flatnav
