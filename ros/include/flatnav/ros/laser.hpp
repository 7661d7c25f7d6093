#pragma once
// Obstacles a planar laser sees, over the static map the planner was given (C++17, plain structs
// like bridge.hpp): the planner node keeps an ObstacleLayer, the sim node simulates the laser. Both
// are flatnav's maps::ObstacleLayer and simulate_scan underneath.

#include <cstdint>
#include <memory>
#include <vector>

#include "flatnav/ros/bridge.hpp"

namespace flatnav::ros_bridge {

/// A round obstacle (the sim node's own world, beyond its map).
struct Circle {
  double x_m = 0.0, y_m = 0.0, radius_m = 0.0;
};

/// One planar scan: beam i at angle_min_rad + i * increment_rad from the sensor's x axis.
struct ScanGeometry {
  double angle_min_rad = 0.0, increment_rad = 0.0;
  double range_min_m = 0.0, range_max_m = 0.0;
};

/// The ranges a level laser at (x_m, y_m), its x axis along the world's, measures against the grid's
/// occupied cells (occupancy above map_server's occupied threshold, as squares; the outside of the
/// grid is not seen) and the circles: exact, range_max_m where a beam hits nothing.
[[nodiscard]] std::vector<float> simulate_scan(const GridData& grid, const std::vector<Circle>& circles, double x_m,
                                               double y_m, const ScanGeometry& scan, int beams);

/// The static map with what scans have seen, and its clearance field kept up to date: a beam's end
/// marks its cell occupied (unless the static map has an obstacle there or next to it), the cells
/// it crossed, up to a cell short of its end, are cleared of earlier marks (never of the static
/// map's obstacles). A beam at or past range_max_m, or shorter than range_min_m, marks nothing and
/// clears up to range_max_m. Builds the static map's clearance field once, here.
class ObstacleLayer {
 public:
  /// A map the planner took (one it refused makes a layer that integrates nothing).
  explicit ObstacleLayer(const GridData& static_map);
  ~ObstacleLayer();
  ObstacleLayer(ObstacleLayer&&) noexcept;
  ObstacleLayer& operator=(ObstacleLayer&&) noexcept;
  /// Integrates a scan taken at (x_m, y_m), its beams turned by yaw_rad; true when a cell changed.
  bool integrate(double x_m, double y_m, double yaw_rad, const ScanGeometry& scan, const std::vector<float>& ranges);
  /// The static map with the marked cells occupied (100).
  [[nodiscard]] GridData combined() const;
  [[nodiscard]] long marked_cells() const;

 private:
  friend class Planner;  // Planner::prepare_map(ObstacleLayer&) takes its grid and field
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace flatnav::ros_bridge
