#pragma once
// Trajectory request files (YAML, SI units, radians):
//
//   lean_limit_deg: 5            # optional
//   keyframes:
//     - t: 0.0
//       x: [0.0, 0.0]            # ball contact position, m
//       v: [0.0, 0.0]            # m/s
//       lean: [0.0, 0.0]         # rad
//       lean_rate: [0.0, 0.0]    # rad/s
//       lean_accel: [0.0, 0.0]   # rad/s^2
//     - t: 3.0
//       x: [2.0, ~]              # ~: free on that axis alone; an absent key: free on both
//
// Keyframe times must increase strictly. Any number of keyframes (2 or more).
// With `auto_time: true` only the first keyframe needs a `t` (others are
// ignored), every keyframe must give x: [x, y], and the durations are chosen
// (see auto_timing.hpp); `smoothness_weight` (default 1) trades time for smoothness.

#include <optional>
#include <string>
#include <vector>

#include "flatnav/primitives/trajectory_request.hpp"

namespace flatnav {

/// Reads and validates a request. Throws InputError naming the file and the problem.
[[nodiscard]] TrajectoryRequest read_trajectory_request(const std::string& path);
[[nodiscard]] TrajectoryRequest parse_trajectory_request(const std::string& text, const std::string& source);

}  // namespace flatnav
