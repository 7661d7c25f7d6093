#pragma once
// A planar state seen from another frame: the frames of a ground robot differ by a translation and a
// yaw (ROS's map -> odom, for one). Positions are moved and turned; velocities and the lean, vectors
// in the plane, are turned; the lean's acceleration too.

#include <array>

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

/// flatnav's lean as an orientation (README, "ROS"): roll -lean_y about x first, then pitch lean_x
/// about the fixed y, no yaw (tf2's setRPY(-lean_y, lean_x, 0)); the body's up axis is then
/// u = R e_z = (sin lean_x cos lean_y, sin lean_y, cos lean_x cos lean_y). Returned as (x, y, z, w).
[[nodiscard]] std::array<double, 4> lean_quaternion_xyzw(double lean_x_rad, double lean_y_rad);

/// The inverse: the lean of a body whose orientation in a frame is the unit quaternion (w, x, y, z),
/// read off its up axis there, whatever the body's heading (its yaw about the vertical).
[[nodiscard]] PlanarLean lean_of_quaternion(double w, double x, double y, double z);

}  // namespace flatnav
