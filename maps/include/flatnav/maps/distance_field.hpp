#pragma once
// Grid distance from a goal over passable cells: 8-connected, diagonal steps
// sqrt(2) cells, no corner cutting (a diagonal step needs both side cells
// passable). The planner's heuristic. Since every step costs at least one
// cell, a Dijkstra with buckets one cell wide is exact and needs no heap.

#include <limits>
#include <vector>

#include "flatnav/maps/clearance.hpp"
#include "flatnav/maps/occupancy_grid.hpp"

namespace flatnav {

struct DistanceField {
  int width = 0;
  int height = 0;
  double resolution_m = 0.0;
  std::vector<double> distance_m;  ///< Per cell; infinity where the goal cannot be reached.

  [[nodiscard]] double at(int ix, int iy) const { return distance_m[std::size_t(iy) * width + ix]; }
  [[nodiscard]] static constexpr double unreachable() { return std::numeric_limits<double>::infinity(); }
};

/// 1 where a cell is passable: not blocking (unknown blocks unless allowed).
[[nodiscard]] std::vector<std::uint8_t> passable_cells(const OccupancyGrid& grid, bool unknown_is_obstacle = true);

/// 1 where a round footprint of this radius fits at the cell centre.
[[nodiscard]] std::vector<std::uint8_t> passable_for_footprint(const OccupancyGrid& grid, const ClearanceField& field,
                                                               double radius_m);

/// Distances (m) from `goal` to every cell over the passable ones. An impassable goal reaches nothing.
[[nodiscard]] DistanceField grid_distance_field(const OccupancyGrid& grid, const std::vector<std::uint8_t>& passable,
                                                CellIndex goal);

}  // namespace flatnav
