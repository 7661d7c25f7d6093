#include "flatnav/maps/occupancy_grid.hpp"

#include <cmath>
#include <cstdio>

namespace flatnav {

CellIndex OccupancyGrid::cell_of(double x_m, double y_m) const {
  return {static_cast<int>(std::floor((x_m - origin_x_m) / resolution_m)),
          static_cast<int>(std::floor((y_m - origin_y_m) / resolution_m))};
}

std::string grid_size_problem(double width, double height) {
  const double cells = width * height;
  char text[160];
  if (!(cells <= kMaxGridCells)) {  // NaN fails this too
    std::snprintf(text, sizeof text, "%.6g x %.6g cells is %.3g cells: the limit is %.3g", width, height, cells,
                  kMaxGridCells);
    return text;
  }
  if (width <= kMaxGridSide && height <= kMaxGridSide) return {};
  std::snprintf(text, sizeof text, "%.0f x %.0f cells: a side may have at most %.0f cells", width, height,
                kMaxGridSide);
  return text;
}

CellCounts count_cells(const OccupancyGrid& grid) {
  CellCounts counts;
  for (Cell c : grid.cells) {
    if (c == Cell::kFree)
      ++counts.free;
    else if (c == Cell::kOccupied)
      ++counts.occupied;
    else
      ++counts.unknown;
  }
  return counts;
}

}  // namespace flatnav
