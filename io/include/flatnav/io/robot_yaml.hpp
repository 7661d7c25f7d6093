#pragma once
// Robot parameter files (YAML, SI units). Every key of RobotModel may appear;
// an absent key keeps the CMU ballbot default; unknown keys are an error.
// Lean limits may be written in radians (lean_limit_rad) or degrees
// (lean_limit_deg), not both.

#include <string>

#include "flatnav/primitives/robot.hpp"
#include "flatnav/primitives/robot_model.hpp"

namespace flatnav {

/// The robot of the file at `path` (read_robot_yaml), or the built-in CMU ballbot when `path` is empty.
[[nodiscard]] Robot load_robot(const std::string& path);

/// Reads and validates a robot file. Throws InputError naming the file and the problem.
[[nodiscard]] RobotModel read_robot_yaml(const std::string& path);

/// Parses robot YAML text; `source` names it in error messages.
[[nodiscard]] RobotModel parse_robot_yaml(const std::string& text, const std::string& source);

/// The first robot key (as in the file format) whose value differs between a and b; "" when none.
[[nodiscard]] std::string first_differing_key(const RobotModel& a, const RobotModel& b);

/// The robot as YAML text (every key, radians).
[[nodiscard]] std::string robot_to_yaml(const RobotModel& model);

}  // namespace flatnav
