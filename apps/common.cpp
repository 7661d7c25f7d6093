#include "common.hpp"

#include <cmath>

#include "flatnav/primitives/io/input_error.hpp"
#include "flatnav/primitives/io/robot_yaml.hpp"

namespace flatnav::apps {

RobotModel load_robot(const std::string& path) { return path.empty() ? RobotModel{} : read_robot_yaml(path); }

void require_positive(const std::string& option, double value) {
  if (!std::isfinite(value) || value <= 0.0) throw InputError(option, "must be a positive finite number");
}

}  // namespace flatnav::apps
