#pragma once
// Helpers every command shares: loading the robot, checking numbers.

#include <string>

#include "flatnav/primitives/robot_model.hpp"

namespace flatnav::apps {

/// The robot from `path`, or the built-in CMU ballbot when `path` is empty.
[[nodiscard]] RobotModel load_robot(const std::string& path);

/// InputError("--name", ...) unless value is finite and positive.
void require_positive(const std::string& option, double value);

}  // namespace flatnav::apps
