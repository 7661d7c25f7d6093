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
// Keyframe times must increase strictly.

#include <optional>
#include <string>
#include <vector>

#include "flatnav/primitives/keyframe.hpp"

namespace flatnav {

struct TrajectoryRequest {
  std::optional<double> lean_limit_rad;  ///< Stretch time until the combined lean stays within it.
  std::vector<Keyframe> keyframes;
};

/// Reads and validates a request. Throws InputError naming the file and the problem.
[[nodiscard]] TrajectoryRequest read_trajectory_request(const std::string& path);
[[nodiscard]] TrajectoryRequest parse_trajectory_request(const std::string& text, const std::string& source);

}  // namespace flatnav
