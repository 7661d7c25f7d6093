#pragma once
// Obstacles a planar laser sees, over the static map the planner was given (C++17, plain structs
// like bridge.hpp): the planner node keeps an ObstacleLayer, the sim node simulates the laser.

#include <cstdint>
#include <vector>

#include "flatnav/ros/bridge.hpp"

namespace flatnav::ros_bridge {

/// A round obstacle (the sim node's own world, beyond its map).
struct Circle {
  double x_m = 0.0, y_m = 0.0, radius_m = 0.0;
};

/// One planar scan: beam i at angle_min_rad + i * increment_rad from the world x axis.
struct ScanGeometry {
  double angle_min_rad = 0.0, increment_rad = 0.0;
  double range_min_m = 0.0, range_max_m = 0.0;
};

/// The ranges a laser at (x_m, y_m) measures against the grid's occupied cells (occupancy 50 or
/// more, as squares; the outside of the grid is not seen) and the circles; range_max_m where a beam
/// hits nothing. Marched at a tenth of a cell, so a hit is within that of the truth.
[[nodiscard]] std::vector<float> simulate_scan(const GridData& grid, const std::vector<Circle>& circles, double x_m,
                                               double y_m, const ScanGeometry& scan, int beams);

/// The static map with what scans have seen: a beam's end marks its cell occupied, the cells it
/// passed through, up to a cell short of its end, are cleared of earlier marks (never of the static
/// map's obstacles). A beam at or past range_max_m, or shorter than range_min_m, marks nothing and
/// clears up to range_max_m.
class ObstacleLayer {
 public:
  explicit ObstacleLayer(GridData static_map);
  /// Integrates a scan taken at (x_m, y_m), its beams turned by yaw_rad; true when a cell changed.
  bool integrate(double x_m, double y_m, double yaw_rad, const ScanGeometry& scan, const std::vector<float>& ranges);
  /// The static map with the marked cells occupied (100).
  [[nodiscard]] GridData combined() const;
  [[nodiscard]] long marked_cells() const { return marked_; }

 private:
  bool cell_of(double x_m, double y_m, std::size_t& index) const;
  GridData static_;
  std::vector<std::uint8_t> marks_;
  long marked_ = 0;
};

}  // namespace flatnav::ros_bridge
