#pragma once
// Helpers every command shares: loading the robot, checking numbers.

#include <string>
#include <vector>

#include "flatnav/primitives/lattice.hpp"
#include "flatnav/primitives/robot_model.hpp"

namespace flatnav::apps {

/// The robot from `path`, or the built-in CMU ballbot when `path` is empty.
[[nodiscard]] RobotModel load_robot(const std::string& path);

/// A file shipped with flatnav (e.g. "maps/depot.yaml" of config/): next to an installed executable
/// (../share/flatnav/), else in the source tree it was built from. Empty when neither exists.
[[nodiscard]] std::string bundled_file(const std::string& relative_path);

/// InputError("--name", ...) unless value is finite and positive.
void require_positive(const std::string& option, double value);

/// InputError("--name", ...) unless value is finite and >= 0.
void require_non_negative(const std::string& option, double value);

/// The primitive library in `path`, or the default lattice's, generated in memory, when it is empty.
/// A library made for another robot, or other limits, than `robot` is bad input: the message names
/// the first key that differs.
[[nodiscard]] PrimitiveLibrary load_library(const std::string& path, const RobotModel& robot);

/// The most samples (rows of a CSV, states of a log) any command makes: bounds time and memory.
inline constexpr double kMaxSamples = 1'000'000;

/// InputError naming `option` unless duration_s / dt_s samples stay within kMaxSamples.
void require_sample_count(const std::string& option, double duration_s, double dt_s);

}  // namespace flatnav::apps
