#pragma once
// `flatnav run --bag`: one trip as a ROS 1 bag (format 2.0), on the topics and in the conventions of
// the ROS nodes (docs/ros.md), so that rosbag info, rqt_bag and rosbag play read it as a robot's
// recording.

#include <string>
#include <vector>

#include "flatnav/io/trip_record.hpp"

namespace flatnav::io {

/// The bag's topics, in connection order.
inline constexpr const char* kBagTopics[] = {"/map",          "/flatnav/plan", "/odom",
                                             "/flatnav/lean", "/flatnav/push", "/flatnav/status"};

/// The trip as a bag's bytes, every stamp start_wall_s + its simulated time:
/// - /map (nav_msgs/OccupancyGrid, latched): the grid, once at the start;
/// - /flatnav/plan (nav_msgs/Path, latched): the first plan, then each re-plan's plan when it made one;
///   a pose every 0.1 s, stamped with its plan time;
/// - /odom (nav_msgs/Odometry, in `map`, child `base_link`; no /tf is written) and /flatnav/lean
///   (geometry_msgs/Vector3Stamped): the simulated robot's true state, every control period;
/// - /flatnav/push (geometry_msgs/Vector3): each push's velocity change (m/s), at its time;
/// - /flatnav/status (std_msgs/String, latched): a JSON event line for the first plan and each re-plan,
///   {"event": "plan ok", "planning_ms": ...} as the planner node publishes it (the time only with a plan).
[[nodiscard]] std::string trip_bag(const TripRecord& trip, double start_wall_s);

}  // namespace flatnav::io
