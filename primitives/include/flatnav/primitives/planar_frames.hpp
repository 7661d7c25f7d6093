#pragma once
// A planar state seen from another frame: the frames of a ground robot differ by a translation and a
// yaw (ROS's map -> odom, for one). Positions are moved and turned; velocities and the lean, vectors
// in the plane, are turned; the lean's acceleration too.

#include "flatnav/primitives/flat_map.hpp"

namespace flatnav {

/// A frame's origin and heading in its parent frame (m, m, rad).
struct PlanarPose {
  double x_m = 0.0, y_m = 0.0, yaw_rad = 0.0;
};

/// The state given in a child frame, in the parent frame where the child sits at `child_in_parent`.
[[nodiscard]] PlanarState in_parent_frame(const PlanarState& in_child, const PlanarPose& child_in_parent);

/// The yaw (rotation about z, rad) of a unit quaternion (w, x, y, z); its roll and pitch are left out.
[[nodiscard]] double yaw_of_quaternion(double w, double x, double y, double z);

/// A lean in a frame: toward +x and toward +y, rad.
struct PlanarLean {
  double x_rad = 0.0, y_rad = 0.0;
};

/// The lean of a body whose orientation in a frame is the unit quaternion (w, x, y, z), read off its
/// up axis there, u = R e_z = (sin lean_x cos lean_y, sin lean_y, cos lean_x cos lean_y): whatever the
/// body's heading (its yaw about the vertical). With no yaw the orientation is roll -lean_y, then
/// pitch lean_x (flatnav's ROS convention, io/rosbag.hpp's lean_quaternion_xyzw).
[[nodiscard]] PlanarLean lean_of_quaternion(double w, double x, double y, double z);

}  // namespace flatnav
