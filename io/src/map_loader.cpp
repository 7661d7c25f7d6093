#include <filesystem>

#include "flatnav/io/map_readers.hpp"
#include "yaml_helpers.hpp"

namespace flatnav {

OccupancyGrid load_map(const std::string& path, const RobotModel& robot, const MapLoadOptions& options) {
  const std::string extension = std::filesystem::path(path).extension().string();
  if (extension == ".yaml" || extension == ".yml") return read_map_server(path);
  if (extension == ".map") return read_moving_ai(path, options.moving_ai_resolution_m);
  if (extension == ".bt" || extension == ".ot") {
    return read_octomap(path, options.z_min_m.value_or(kFloorClearance_m), options.z_max_m.value_or(robot.height_m));
  }
  throw InputError(path, "unknown map format (expected .yaml, .map, .bt or .ot)");
}

}  // namespace flatnav
