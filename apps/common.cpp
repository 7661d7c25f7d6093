#include "common.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <system_error>

#include "flatnav/primitives/io/input_error.hpp"
#include "flatnav/primitives/io/primitive_library_yaml.hpp"
#include "flatnav/primitives/io/robot_yaml.hpp"

namespace flatnav::apps {

RobotModel load_robot(const std::string& path) { return path.empty() ? RobotModel{} : read_robot_yaml(path); }

std::string bundled_file(const std::string& relative_path) {
  namespace fs = std::filesystem;
  std::error_code error;
  const fs::path exe = fs::read_symlink("/proc/self/exe", error);
  if (!error) {
    const fs::path installed = exe.parent_path().parent_path() / "share" / "flatnav" / relative_path;
    if (fs::exists(installed, error)) return installed.string();
  }
  const fs::path source = fs::path(FLATNAV_SOURCE_DIR) / "config" / relative_path;
  return fs::exists(source, error) ? source.string() : std::string{};
}

void require_non_negative(const std::string& option, double value) {
  if (!std::isfinite(value) || value < 0.0) throw InputError(option, "must be a finite number >= 0");
}

PrimitiveLibrary load_library(const std::string& path, const RobotModel& robot) {
  if (path.empty()) return generate_library(flat_constants(robot), default_lattice(robot));
  LibraryFile file = read_library_yaml(path);
  if (const std::string key = first_differing_key(file.robot, robot); !key.empty()) {
    throw InputError(path, "was made for another robot: its " + key + " differs from the robot's (regenerate it, or pass its --robot)");
  }
  if (std::abs(file.library.lattice.lean_limit_rad - robot.lean_limit_rad) > 1e-12) {
    throw InputError(path, "was made for another lean limit: its lattice lean_limit_deg differs from the robot's lean_limit");
  }
  if (std::abs(file.library.lattice.speed_limit_mps - robot.speed_limit_mps) > 1e-12) {
    throw InputError(path, "was made for another speed limit: its lattice speed_limit_mps differs from the robot's");
  }
  return std::move(file.library);
}

void require_sample_count(const std::string& option, double duration_s, double dt_s) {
  const double samples = duration_s / dt_s;
  if (!(samples <= kMaxSamples)) {
    char text[200];
    std::snprintf(text, sizeof text, "the result would last %.6g s, %.3g samples at %.6g s each: the limit is %.0f samples",
                  duration_s, samples, dt_s, kMaxSamples);
    throw InputError(option, text);
  }
}

void require_positive(const std::string& option, double value) {
  if (!std::isfinite(value) || value <= 0.0) throw InputError(option, "must be a positive finite number");
}

}  // namespace flatnav::apps
