#pragma once
// The nodes' message conversions (C++17), in one place so that the planner and the simulated robot
// read each other's messages the same way. The conventions (README, "ROS"):
// - Odometry: pose.position x, y (m), twist.linear x, y (m/s) in the map frame. The body's lean is
//   the orientation: lean_x (toward +x) a rotation about +y, lean_y (toward +y) one about -x, and
//   their rates twist.angular.y and -twist.angular.x.
//   The orientation is taken to have no yaw (the simulated robot's has none); one that is not a
//   unit quaternion is refused. Odometry in another frame than the planner's (the sim's `odom`) is
//   brought into it through tf, at its stamp.
// - /flatnav/trajectory (std_msgs/Float64MultiArray): dim[0] the samples (every control period),
//   dim[1] the kTrajectoryColumns; data_offset 2, data[0] the plan's lean limit (rad), data[1] the
//   plan's number (counts up from 1). No samples: no plan, hold where you are.
// - /flatnav/feedforward (std_msgs/Float64MultiArray): kFeedforwardFields, for the current instant;
//   one per odometry message, also when not tracking (all zero but t_s, plan and tracking = 0).
//   `plan` is the number of the plan it belongs to: a simulation in lockstep waits until it holds it.

#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/Twist.h>
#include <nav_msgs/OccupancyGrid.h>
#include <nav_msgs/Odometry.h>
#include <nav_msgs/Path.h>
#include <sensor_msgs/JointState.h>
#include <std_msgs/Float64MultiArray.h>
#include <trajectory_msgs/MultiDOFJointTrajectory.h>

#include <algorithm>

#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "flatnav/ros/bridge.hpp"

namespace flatnav::ros_msgs {

using ros_bridge::ControlStep;
using ros_bridge::GridData;
using ros_bridge::PlanarStateData;
using ros_bridge::TrajectoryPoint;

inline constexpr const char* kTrajectoryColumns =
    "t_s,x_m,y_m,vx_mps,vy_mps,lean_x_rad,lean_y_rad,lean_rate_x_radps,lean_rate_y_radps,lean_accel_x_radps2,"
    "lean_accel_y_radps2,torque_x_nm,torque_y_nm";
inline constexpr int kTrajectoryWidth = 13;
inline constexpr const char* kFeedforwardFields =
    "t_s,lean_x_rad,lean_y_rad,lean_rate_x_radps,lean_rate_y_radps,torque_x_nm,torque_y_nm,lean_command_limit_rad,"
    "stopping,tracking,plan";
inline constexpr int kFeedforwardWidth = 11;
inline constexpr std::size_t kTrajectoryOffset = 2;

/// The map's content; false for a map rotated about its origin (the YAML reader refuses those too).
inline bool grid_from_message(const nav_msgs::OccupancyGrid& msg, GridData& g) {
  const geometry_msgs::Quaternion& q = msg.info.origin.orientation;
  const bool unrotated = std::abs(q.x) < 1e-9 && std::abs(q.y) < 1e-9 && std::abs(q.z) < 1e-9;
  if (!unrotated) return false;
  g.width = static_cast<int>(msg.info.width), g.height = static_cast<int>(msg.info.height);
  g.resolution_m = msg.info.resolution;
  g.origin_x_m = msg.info.origin.position.x, g.origin_y_m = msg.info.origin.position.y;
  g.data.assign(msg.data.begin(), msg.data.end());
  return true;
}

inline nav_msgs::OccupancyGrid grid_message(const GridData& g, const std::string& frame) {
  nav_msgs::OccupancyGrid msg;
  msg.header.frame_id = frame;
  msg.info.width = static_cast<unsigned>(g.width), msg.info.height = static_cast<unsigned>(g.height);
  msg.info.resolution = static_cast<float>(g.resolution_m);
  msg.info.origin.position.x = g.origin_x_m, msg.info.origin.position.y = g.origin_y_m;
  msg.info.origin.orientation.w = 1.0;
  msg.data.assign(g.data.begin(), g.data.end());
  return msg;
}

/// The lean as an orientation (roll = -lean_y, pitch = lean_x, no yaw): the bridge's convention.
inline geometry_msgs::Quaternion lean_orientation(double lean_x_rad, double lean_y_rad) {
  const std::array<double, 4> xyzw = ros_bridge::lean_quaternion_xyzw(lean_x_rad, lean_y_rad);
  geometry_msgs::Quaternion q;
  q.x = xyzw[0], q.y = xyzw[1], q.z = xyzw[2], q.w = xyzw[3];
  return q;
}

/// The state in the odometry's frame; a NaN position when the orientation is not a unit quaternion (so
/// it is refused as not finite). The lean comes from the body's up axis, so a robot may face any way;
/// the twist is in the body's frame (child_frame_id, as nav_msgs/Odometry specifies), so it is turned
/// by the body's heading: velocity, and the lean rates (lean_x' about y, lean_y' about -x).
inline PlanarStateData state_from_odometry(const nav_msgs::Odometry& msg) {
  PlanarStateData s;
  const geometry_msgs::Quaternion& q = msg.pose.pose.orientation;
  if (!(std::abs(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z - 1.0) < 1e-6)) {
    s.x_m = std::nan("");
    return s;
  }
  const geometry_msgs::Vector3 &v = msg.twist.twist.linear, &w = msg.twist.twist.angular;
  PlanarStateData in_body;  // the twist alone, in the body's frame
  in_body.vx_mps = v.x, in_body.vy_mps = v.y, in_body.lean_rate_x_radps = w.y, in_body.lean_rate_y_radps = -w.x;
  s = ros_bridge::in_parent_frame(in_body, msg.pose.pose.position.x, msg.pose.pose.position.y,
                                  ros_bridge::yaw_of_quaternion(q.w, q.x, q.y, q.z));
  const std::array<double, 2> lean = ros_bridge::lean_of_quaternion(q.w, q.x, q.y, q.z);
  s.lean_x_rad = lean[0], s.lean_y_rad = lean[1];
  return s;
}

/// Standard deviations of the odometry a ballbot's encoders and IMU give (the simulated robot's):
/// position drift 1 cm, lean (roll, pitch) 0.1 degree, ball speed 1 cm/s, lean rate 0.5 deg/s. What
/// the robot does not measure (height, heading and their rates) gets 1e6, "unknown", so that an EKF
/// (robot_localization) takes the message instead of refusing all-zero covariances.
inline void set_odometry_covariances(nav_msgs::Odometry& msg) {
  constexpr double kUnknown = 1e6, kDeg = M_PI / 180.0;
  const std::array<double, 6> pose{1e-4, 1e-4, kUnknown, std::pow(0.1 * kDeg, 2), std::pow(0.1 * kDeg, 2), kUnknown};
  const std::array<double, 6> twist{1e-4, 1e-4, kUnknown, std::pow(0.5 * kDeg, 2), std::pow(0.5 * kDeg, 2), kUnknown};
  for (int i = 0; i < 6; ++i) {
    msg.pose.covariance[static_cast<std::size_t>(7 * i)] = pose[static_cast<std::size_t>(i)];
    msg.twist.covariance[static_cast<std::size_t>(7 * i)] = twist[static_cast<std::size_t>(i)];
  }
}

inline nav_msgs::Odometry odometry_message(const PlanarStateData& s, const std::string& frame,
                                           const std::string& child) {
  nav_msgs::Odometry msg;
  msg.header.frame_id = frame;
  msg.child_frame_id = child;
  msg.pose.pose.position.x = s.x_m, msg.pose.pose.position.y = s.y_m;
  msg.pose.pose.orientation = lean_orientation(s.lean_x_rad, s.lean_y_rad);
  msg.twist.twist.linear.x = s.vx_mps, msg.twist.twist.linear.y = s.vy_mps;
  msg.twist.twist.angular.y = s.lean_rate_x_radps, msg.twist.twist.angular.x = -s.lean_rate_y_radps;
  set_odometry_covariances(msg);
  return msg;
}

inline std_msgs::Float64MultiArray trajectory_message(const std::vector<TrajectoryPoint>& samples,
                                                      double lean_limit_rad, long plan) {
  std_msgs::Float64MultiArray msg;
  msg.layout.dim.resize(2);
  msg.layout.dim[0].label = "samples";
  msg.layout.dim[0].size = static_cast<unsigned>(samples.size());
  msg.layout.dim[0].stride = static_cast<unsigned>(samples.size() * kTrajectoryWidth);
  msg.layout.dim[1].label = kTrajectoryColumns;
  msg.layout.dim[1].size = kTrajectoryWidth;
  msg.layout.dim[1].stride = kTrajectoryWidth;
  msg.layout.data_offset = kTrajectoryOffset;
  msg.data.reserve(kTrajectoryOffset + samples.size() * kTrajectoryWidth);
  msg.data.push_back(lean_limit_rad);
  msg.data.push_back(static_cast<double>(plan));
  for (const TrajectoryPoint& p : samples) {
    const PlanarStateData& s = p.state;
    for (double v : {p.t_s, s.x_m, s.y_m, s.vx_mps, s.vy_mps, s.lean_x_rad, s.lean_y_rad, s.lean_rate_x_radps,
                     s.lean_rate_y_radps, p.lean_accel_x_radps2, p.lean_accel_y_radps2, p.torque_x_nm, p.torque_y_nm})
      msg.data.push_back(v);
  }
  return msg;
}

/// A trajectory message's plan number and samples (none: hold); false when it is not one (wrong
/// layout, order or values).
inline bool trajectory_from_message(const std_msgs::Float64MultiArray& msg, long& plan,
                                    std::vector<TrajectoryPoint>& out) {
  out.clear();
  const std::size_t offset = msg.layout.data_offset;
  if (msg.layout.dim.size() != 2 || msg.layout.dim[1].size != kTrajectoryWidth || offset != kTrajectoryOffset ||
      offset > msg.data.size() || (msg.data.size() - offset) % kTrajectoryWidth != 0 || !std::isfinite(msg.data[1]))
    return false;
  plan = static_cast<long>(msg.data[1]);
  for (std::size_t i = offset; i + kTrajectoryWidth <= msg.data.size(); i += kTrajectoryWidth) {
    const double* d = &msg.data[i];
    for (int j = 0; j < kTrajectoryWidth; ++j)
      if (!std::isfinite(d[j])) return false;
    TrajectoryPoint p;
    p.t_s = d[0];
    p.state = {d[1], d[2], d[3], d[4], d[5], d[6], d[7], d[8]};
    p.lean_accel_x_radps2 = d[9], p.lean_accel_y_radps2 = d[10], p.torque_x_nm = d[11], p.torque_y_nm = d[12];
    if (!out.empty() && !(p.t_s > out.back().t_s)) return false;
    out.push_back(p);
  }
  return true;
}

/// The answer to the odometry stamped t_s: the feed-forward of the current instant when tracking
/// (every control step has one, so that a simulation in lockstep knows the step was answered).
inline std_msgs::Float64MultiArray feedforward_message(const ControlStep& step, double t_s, long plan) {
  std_msgs::Float64MultiArray msg;
  msg.layout.dim.resize(1);
  msg.layout.dim[0].label = kFeedforwardFields;
  msg.layout.dim[0].size = kFeedforwardWidth;
  msg.layout.dim[0].stride = kFeedforwardWidth;
  const TrajectoryPoint& r = step.reference;
  msg.data = {t_s,
              r.state.lean_x_rad,
              r.state.lean_y_rad,
              r.state.lean_rate_x_radps,
              r.state.lean_rate_y_radps,
              r.torque_x_nm,
              r.torque_y_nm,
              step.lean_command_limit_rad,
              step.stopping ? 1.0 : 0.0,
              step.tracking ? 1.0 : 0.0,
              static_cast<double>(plan)};
  return msg;
}

/// A pose per sample (the plan sampled at the Path's period), each stamped with its plan time.
inline nav_msgs::Path path_message(const std::vector<TrajectoryPoint>& samples, const std::string& frame) {
  nav_msgs::Path path;
  path.header.frame_id = frame;
  if (samples.empty()) return path;
  path.header.stamp = ros::Time(std::max(0.0, samples.front().t_s));
  for (const TrajectoryPoint& p : samples) {
    geometry_msgs::PoseStamped pose;
    pose.header.frame_id = frame;
    pose.header.stamp = ros::Time(std::max(0.0, p.t_s));
    pose.pose.position.x = p.state.x_m, pose.pose.position.y = p.state.y_m;
    pose.pose.orientation.w = 1.0;
    path.poses.push_back(pose);
  }
  return path;
}

/// The plan as trajectory_msgs/MultiDOFJointTrajectory, one joint "base" (the ball's centre in the
/// planning frame), a point per sample, time_from_start from the first sample (the header's stamp):
/// transforms[0] the position (z 0) with the lean as the rotation (lean_orientation);
/// velocities[0] the ball velocity and, as the angular part, the lean rates (x = -lean_rate_y,
/// y = lean_rate_x); accelerations[0] the ball acceleration (central differences of the sampled
/// velocity) and the lean accelerations the same way round.
inline trajectory_msgs::MultiDOFJointTrajectory joint_trajectory_message(const std::vector<TrajectoryPoint>& samples,
                                                                         const std::string& frame) {
  trajectory_msgs::MultiDOFJointTrajectory msg;
  msg.header.frame_id = frame;
  msg.joint_names = {"base"};
  if (samples.empty()) return msg;
  const double t0 = samples.front().t_s;
  msg.header.stamp = ros::Time(std::max(0.0, t0));
  msg.points.resize(samples.size());
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const TrajectoryPoint& p = samples[i];
    const PlanarStateData& s = p.state;
    const TrajectoryPoint& before = samples[i == 0 ? 0 : i - 1];
    const TrajectoryPoint& after = samples[std::min(i + 1, samples.size() - 1)];
    const double dt = after.t_s - before.t_s;
    trajectory_msgs::MultiDOFJointTrajectoryPoint& point = msg.points[i];
    point.transforms.resize(1), point.velocities.resize(1), point.accelerations.resize(1);
    point.transforms[0].translation.x = s.x_m, point.transforms[0].translation.y = s.y_m;
    point.transforms[0].rotation = lean_orientation(s.lean_x_rad, s.lean_y_rad);
    point.velocities[0].linear.x = s.vx_mps, point.velocities[0].linear.y = s.vy_mps;
    point.velocities[0].angular.x = -s.lean_rate_y_radps, point.velocities[0].angular.y = s.lean_rate_x_radps;
    if (dt > 0.0) {
      point.accelerations[0].linear.x = (after.state.vx_mps - before.state.vx_mps) / dt;
      point.accelerations[0].linear.y = (after.state.vy_mps - before.state.vy_mps) / dt;
    }
    point.accelerations[0].angular.x = -p.lean_accel_y_radps2, point.accelerations[0].angular.y = p.lean_accel_x_radps2;
    point.time_from_start = ros::Duration(std::max(0.0, p.t_s - t0));
  }
  return msg;
}

/// The instantaneous command for a balancing controller, as sensor_msgs/JointState: the joints
/// "ball_x" and "ball_y" (position m, velocity m/s, effort: the torque feed-forward about the ball's
/// axis that drives it along x or y, N m) and "lean_x" and "lean_y" (position rad, velocity rad/s,
/// effort 0), at the odometry's stamp. Not tracking: all zero (hold).
inline sensor_msgs::JointState command_message(const ControlStep& step, const ros::Time& stamp) {
  sensor_msgs::JointState msg;
  msg.header.stamp = stamp;
  msg.name = {"ball_x", "ball_y", "lean_x", "lean_y"};
  const TrajectoryPoint& r = step.reference;
  const PlanarStateData& s = r.state;
  if (step.tracking) {
    msg.position = {s.x_m, s.y_m, s.lean_x_rad, s.lean_y_rad};
    msg.velocity = {s.vx_mps, s.vy_mps, s.lean_rate_x_radps, s.lean_rate_y_radps};
    msg.effort = {r.torque_x_nm, r.torque_y_nm, 0.0, 0.0};
  } else {
    msg.position = msg.velocity = msg.effort = {0.0, 0.0, 0.0, 0.0};
  }
  return msg;
}

/// The reference velocity as geometry_msgs/Twist (planning frame; zero when not tracking).
inline geometry_msgs::Twist velocity_message(const ControlStep& step) {
  geometry_msgs::Twist msg;
  if (step.tracking) msg.linear.x = step.reference.state.vx_mps, msg.linear.y = step.reference.state.vy_mps;
  return msg;
}

inline std::string json_escaped(const std::string& text) {
  std::string out;
  for (char c : text) {
    if (c == '"' || c == '\\') out += '\\';
    out += (static_cast<unsigned char>(c) < 0x20) ? ' ' : c;
  }
  return out;
}

}  // namespace flatnav::ros_msgs
