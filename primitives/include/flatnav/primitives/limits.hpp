#pragma once
// The motion limits, flatnav's safety contract, in one place: what a plan
// keeps (the normal lean and the speed), what recovery may use (the emergency
// lean), and the quantities derived from them (the lean-limited acceleration,
// the outer loop's command limit, the emergency plans' margin). Built
// from the robot; the primitive library and every plan carry the limits they
// were made within.

#include <algorithm>
#include <cmath>

#include "flatnav/primitives/robot_model.hpp"

namespace flatnav {

/// What a trajectory must keep: the combined lean, and the speed (a non-positive or infinite speed
/// limit is no limit).
struct ChainLimits {
  double lean_limit_rad = 0.0;
  double speed_limit_mps = 0.0;

  [[nodiscard]] bool limits_speed() const { return std::isfinite(speed_limit_mps) && speed_limit_mps > 0.0; }
  /// The acceleration a lean at the limit gives a ball on flat ground, g tan(lean limit).
  [[nodiscard]] double accel_mps2(double gravity_mps2) const { return gravity_mps2 * std::tan(lean_limit_rad); }
};

/// The robot's limits: normal driving and recovery.
struct Limits {
  /// Emergency stops and rejoins are planned this far under the emergency limit (1.5 degrees), and the
  /// lean command is capped there while recovering: the balancer's overshoot has this much room below
  /// the emergency limit, which bounds the executed lean.
  static constexpr double kEmergencyPlanMargin_rad = 0.026;

  ChainLimits normal;               ///< Plans keep these.
  double emergency_lean_rad = 0.0;  ///< Recovery only.
  double gravity_mps2 = 9.81;

  /// g tan(normal lean limit): the braking deceleration plans are sized for.
  [[nodiscard]] double accel_mps2() const { return normal.accel_mps2(gravity_mps2); }
  /// The lean command limit in normal driving: the normal limit itself. A controller's correction
  /// never takes the commanded lean past the limit the plan keeps (the command is saturated).
  [[nodiscard]] double command_lean_rad() const { return normal.lean_limit_rad; }
  /// The lean limit emergency stops and rejoins are planned to.
  [[nodiscard]] double emergency_plan_lean_rad() const {
    return std::max(normal.lean_limit_rad, emergency_lean_rad - kEmergencyPlanMargin_rad);
  }
  /// The lean command limit while recovering: the emergency plans' own limit, not the emergency limit
  /// itself (commanded up to that, the balancer overshot it when a second push came during a stop).
  [[nodiscard]] double recovery_command_lean_rad() const { return emergency_plan_lean_rad(); }
};

/// The robot's limits.
[[nodiscard]] inline Limits limits_of(const RobotModel& robot) {
  return {{robot.lean_limit_rad, robot.speed_limit_mps}, robot.emergency_lean_limit_rad, robot.gravity_mps2};
}

}  // namespace flatnav
