#pragma once
// A 2-D occupancy grid in the world frame: cell (ix, iy) covers
// [origin + ix*res, origin + (ix+1)*res) x [origin_y + iy*res, ...), row 0 at
// the bottom (y up), as ROS map_server stores it.

#include <cstdint>
#include <string>
#include <vector>

#include "flatnav/maps/detail/zeroed_array.hpp"

namespace flatnav {

enum class Cell : std::uint8_t { kFree = 0, kOccupied = 1, kUnknown = 2 };

/// A map's cells: a std::vector whose megabytes come in huge pages (a page fault per 2 MiB).
using CellVector = std::vector<Cell, detail::HugePageAllocator<Cell>>;

struct CellIndex {
  int ix = 0;
  int iy = 0;
  friend bool operator==(const CellIndex&, const CellIndex&) = default;
};

struct OccupancyGrid {
  int width = 0;
  int height = 0;
  double resolution_m = 0.0;
  double origin_x_m = 0.0;  ///< World x of the lower-left corner of cell (0, 0).
  double origin_y_m = 0.0;
  CellVector cells;  ///< width * height, index iy * width + ix.

  [[nodiscard]] bool contains(int ix, int iy) const { return ix >= 0 && iy >= 0 && ix < width && iy < height; }
  [[nodiscard]] Cell at(int ix, int iy) const { return cells[static_cast<std::size_t>(iy) * width + ix]; }
  [[nodiscard]] Cell& at(int ix, int iy) { return cells[static_cast<std::size_t>(iy) * width + ix]; }
  /// The cell holding a world point (may be outside the grid).
  [[nodiscard]] CellIndex cell_of(double x_m, double y_m) const;
  /// World coordinates of a cell's centre.
  [[nodiscard]] double center_x_m(int ix) const { return origin_x_m + (ix + 0.5) * resolution_m; }
  [[nodiscard]] double center_y_m(int iy) const { return origin_y_m + (iy + 0.5) * resolution_m; }
};

/// The most cells a grid may have. Every grid flatnav builds from a map (the clearance field, the
/// footprint grid and its coarse version) has at most the map's cells, so this one bound, checked by
/// every map reader before it allocates, bounds them all.
inline constexpr double kMaxGridCells = 1e8;
/// The most cells a grid's side may have: the distance transform's exact integer arithmetic holds for
/// rows of up to 2^20 cells.
inline constexpr double kMaxGridSide = 1e6;

/// Why a grid of width x height cells is too large (in cells, or along a side), naming the limit;
/// empty when it is not. Takes doubles so that no count can overflow on the way in.
[[nodiscard]] std::string grid_size_problem(double width, double height);

struct CellCounts {
  long free = 0;
  long occupied = 0;
  long unknown = 0;
};

[[nodiscard]] CellCounts count_cells(const OccupancyGrid& grid);

/// Whether a cell blocks the robot: occupied always, unknown unless the caller allows it.
[[nodiscard]] inline bool blocks(Cell cell, bool unknown_is_obstacle) {
  return cell == Cell::kOccupied || (cell == Cell::kUnknown && unknown_is_obstacle);
}

}  // namespace flatnav
