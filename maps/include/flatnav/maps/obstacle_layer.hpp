#pragma once
// Obstacles a planar range sensor sees, over a static map: an occupancy grid that scans mark and
// clear, and the list of cells whose blocking changed, for ClearanceField::update. The layer is the
// map a robot with a laser plans on; it does no planning itself.

#include <array>
#include <cstdint>
#include <vector>

#include "flatnav/maps/occupancy_grid.hpp"

namespace flatnav {

/// One planar scan: beam i points at angle_min_rad + i * increment_rad from the sensor's x axis.
/// A range below range_min_m, at or past range_max_m, or not finite is no hit.
struct ScanGeometry {
  double angle_min_rad = 0.0;
  double increment_rad = 0.0;
  double range_min_m = 0.0;
  double range_max_m = 0.0;
};

/// A round obstacle that a grid does not hold (a simulated world's).
struct Disc {
  std::array<double, 2> p_W_m{};  ///< The centre.
  double radius_m = 0.0;
};

/// The ranges a sensor at p_WS_m, turned by yaw_WS_rad, measures against the grid's occupied cells
/// (as filled squares; the outside of the grid is not seen) and the discs: exact distances along each
/// beam, range_max_m where a beam hits nothing within it. A sensor inside an occupied cell or a disc
/// measures 0. Empty for a pose or geometry that is not finite.
[[nodiscard]] std::vector<float> simulate_scan(const OccupancyGrid& grid, const std::vector<Disc>& discs,
                                               const std::array<double, 2>& p_WS_m, double yaw_WS_rad,
                                               const ScanGeometry& scan, std::size_t beams);

class ObstacleLayer {
 public:
  /// Nothing seen yet: the layer is the static map.
  explicit ObstacleLayer(OccupancyGrid static_map);

  /// Integrates a scan from a sensor at p_WS_m turned by yaw_WS_rad (world frame). A hit's end cell
  /// is marked occupied, unless it is the static map's obstacle or next to one (that is the static
  /// obstacle seen: a range a little short of a wall would otherwise mark and clear a rim of cells
  /// along every wall, each a change of the clearance field that is at most a cell); the cells its beam crosses up to a
  /// cell short of the end are cleared of earlier marks (a beam grazing the rim of a marked obstacle would otherwise
  /// clear it every other scan). A beam with no hit clears up to range_max_m. The static map's own cells never change.
  /// Returns whether any cell changed; a pose or geometry that is not finite changes nothing.
  bool integrate(const std::array<double, 2>& p_WS_m, double yaw_WS_rad, const ScanGeometry& scan, const float* ranges,
                 std::size_t beams);

  /// The static map with the marked cells occupied.
  [[nodiscard]] const OccupancyGrid& grid() const { return grid_; }
  /// The cells marked or cleared since the last take_changes() (each once; a cell marked and then
  /// cleared again is listed too: it changed nothing, which ClearanceField::update finds cheaply).
  [[nodiscard]] std::vector<CellIndex> take_changes();
  [[nodiscard]] bool has_changes() const { return !changes_.empty(); }
  [[nodiscard]] long marked_cells() const { return marked_; }

 private:
  void set(std::size_t cell, bool marked);
  [[nodiscard]] bool by_static_obstacle(std::size_t cell) const;
  /// Clears the marks of the cells the segment from (x0, y0) crosses until `length_m` along the
  /// unit (dx, dy), except `keep`.
  void clear_along(double x0, double y0, double dx, double dy, double length_m, std::size_t keep);
  OccupancyGrid grid_;
  CellVector static_;
  std::vector<std::uint8_t> marked_cell_, listed_;
  std::vector<CellIndex> changes_;
  long marked_ = 0;
  long cell_changes_ = 0;
};

}  // namespace flatnav
