#pragma once
// A robot ready to plan with and simulate: its parameters, and what flatnav
// derives from them (the flat map's constants, the limits), derived once
// where the robot is built. Code above the math core holds a Robot, not a
// RobotModel beside its constants.

#include "flatnav/primitives/limits.hpp"
#include "flatnav/primitives/robot_model.hpp"

namespace flatnav {

/// A RobotModel with its FlatConstants and Limits. Immutable: a different robot is a new Robot.
class Robot {
 public:
  /// Derives the constants and limits. Precondition: model.validate().valid() (the readers and the CLI
  /// check it where the parameters come in). Implicit, so that a RobotModel stands in where a Robot
  /// is asked for (tests, a one-off simulation); code that keeps a robot builds the Robot once.
  /// Construction also runs a lean-stretched segment and a stop for this robot and discards them
  /// (a few microseconds once the process is warm): the solver's code and tables are then in memory
  /// and in cache, so the first solve a caller times is not a cold one.
  Robot(const RobotModel& model = {});  // NOLINT(google-explicit-constructor)

  [[nodiscard]] const RobotModel& model() const { return model_; }
  [[nodiscard]] const FlatConstants& flat() const { return flat_; }
  [[nodiscard]] const Limits& limits() const { return limits_; }
  [[nodiscard]] double footprint_radius_m() const { return model_.footprint_radius_m; }
  [[nodiscard]] double control_period_s() const { return 1.0 / model_.control_rate_hz; }

 private:
  RobotModel model_;
  FlatConstants flat_;
  Limits limits_;
};

}  // namespace flatnav
