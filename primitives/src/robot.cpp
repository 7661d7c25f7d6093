#include "flatnav/primitives/robot.hpp"

#include "flatnav/primitives/keyframe.hpp"
#include "flatnav/primitives/stopping.hpp"
#include "flatnav/primitives/time_scaling.hpp"

namespace flatnav {
namespace {

/// The single-segment paths every caller takes first: a 2 m rest-to-rest move in 1 s stretched to
/// the lean limit and then to the speed limit (the QP's fast path, the exact lean and speed maxima,
/// both stretches), and a stop from a moving, leaning state (the free-end pattern, the stretch that
/// re-solves).
void warm_solver(const FlatConstants& k, const Limits& limits) {
  Keyframe from, to;
  for (int axis = 0; axis < 2; ++axis) {
    from.axes[axis] = {0.0, 0.0, 0.0, 0.0, 0.0};
    to.axes[axis] = from.axes[axis];
  }
  to.axes[0].x_m = 2.0;
  const StretchResult warm =
      stretch_to_limits(k, planar_problem(from, to), 1.0, limits.normal.lean_limit_rad, limits.normal.speed_limit_mps);
  static_cast<void>(warm);
  const PlanarState moving{AxisState{0.0, 0.8, 0.03, 0.0, 0.0}, AxisState{0.0, 0.3, 0.01, 0.0, 0.0}};
  static_cast<void>(stopping_trajectory(k, moving, limits.normal.lean_limit_rad, limits.emergency_lean_rad));
}

}  // namespace

Robot::Robot(const RobotModel& model) : model_(model), flat_(flat_constants(model)), limits_(limits_of(model)) {
  warm_solver(flat_, limits_);
}

}  // namespace flatnav
