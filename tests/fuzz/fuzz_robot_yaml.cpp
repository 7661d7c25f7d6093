// libFuzzer target: the robot YAML reader. Any input either parses into a valid value or throws InputError.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>

#include "flatnav/io/input_error.hpp"
#include "flatnav/io/robot_yaml.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const flatnav::RobotModel robot = flatnav::parse_robot_yaml(text, "fuzz");
    if (!(robot.lean_limit_rad > 0.0) || !std::isfinite(robot.ball_radius_m)) __builtin_trap();
  } catch (const flatnav::InputError&) {
  }
  return 0;
}
