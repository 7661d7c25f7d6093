#include "common.hpp"

#include <cmath>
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
  return path.empty() ? generate_library(flat_constants(robot), default_lattice(robot)) : read_library_yaml(path).library;
}

void require_positive(const std::string& option, double value) {
  if (!std::isfinite(value) || value <= 0.0) throw InputError(option, "must be a positive finite number");
}

}  // namespace flatnav::apps
