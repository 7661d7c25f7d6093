#pragma once
// The clearance field: the exact Euclidean distance transform of the blocking
// cells (Felzenszwalb & Huttenlocher, linear time), in metres, and the round
// footprint check against it. Outside the map counts as blocked: a plan must
// stay on its map.

#include <array>
#include <cstdint>
#include <vector>

#include "flatnav/maps/detail/zeroed_array.hpp"
#include "flatnav/maps/occupancy_grid.hpp"

namespace flatnav {

class ClearanceField {
 public:
  /// Distances for `grid`; unknown cells block unless unknown_is_obstacle is false.
  ClearanceField(const OccupancyGrid& grid, bool unknown_is_obstacle = true);

  /// Centre-to-centre distance from cell (ix, iy) to the nearest blocking cell, m (0 in one).
  [[nodiscard]] float cell_distance_m(int ix, int iy) const { return distance_m_[std::size_t(iy) * width_ + ix]; }

  /// A guaranteed lower bound on the distance from a world point to any blocking cell
  /// (as a filled square) or to the outside of the map, m; 0 outside or inside a blocking cell.
  /// It is the cell's EDT value less the point's offset from its cell centre and half a cell diagonal.
  [[nodiscard]] double clearance_lower_bound_m(double x_m, double y_m) const;

  /// A guaranteed upper bound on the same distance: the square of the cell's nearest blocking cell
  /// is at most its centre distance plus the point's offset less half a cell away. Together with the
  /// lower bound it brackets the truth within 1.62 cells, which settles most footprint checks
  /// without the exact query. 0 outside the map.
  [[nodiscard]] double clearance_upper_bound_m(double x_m, double y_m) const;

  /// The exact distance from a world point to the nearest blocking cell (as a filled square) or
  /// to the outside of the map, m, whenever it is below `search_m`; otherwise some value >= search_m
  /// (never more than the truth). When the lower bound cannot decide, it looks at two cells in each
  /// row within search_m (the nearest blocking cell on either side of the point's column).
  [[nodiscard]] double clearance_m(double x_m, double y_m, double search_m) const;

  /// True when a disk of this radius at the point touches nothing: exact, not conservative (a
  /// footprint 1 mm from a wall or from the map's edge is free).
  [[nodiscard]] bool footprint_free(double x_m, double y_m, double radius_m) const {
    return clearance_m(x_m, y_m, radius_m + resolution_m_) > radius_m;
  }

  [[nodiscard]] double max_clearance_m() const { return max_clearance_m_; }
  [[nodiscard]] int width() const { return width_; }
  [[nodiscard]] int height() const { return height_; }
  [[nodiscard]] double resolution_m() const { return resolution_m_; }
  [[nodiscard]] double origin_x_m() const { return origin_x_m_; }
  [[nodiscard]] double origin_y_m() const { return origin_y_m_; }

 private:
  int width_ = 0, height_ = 0;
  double resolution_m_ = 0.0, origin_x_m_ = 0.0, origin_y_m_ = 0.0;
  double max_clearance_m_ = 0.0;
  // Large, and written once: in huge pages where the kernel allows them (one page fault per 2 MiB).
  detail::ZeroedArray<float> distance_m_;
  // Per cell, how many cells away the nearest blocking cell of its row is, leftwards and rightwards
  // (0 on a blocking cell; kNoBlockedCell when that side of the row has none). Runs longer than
  // 65,534 cells are recorded as 65,534: far past any search distance, and an under-report only.
  // 4 bytes a cell, as much again as the distances: the exact clearance's index.
  static constexpr std::uint16_t kNoBlockedCell = 0xFFFF;
  detail::ZeroedArray<std::uint16_t> blocked_left_, blocked_right_;
  void index_row_neighbours();
};

/// True when every point of the straight line from a to b (sampled at half a cell) has at least
/// `clearance_m` of exact clearance.
[[nodiscard]] bool line_keeps_clearance(const ClearanceField& field, const std::array<double, 2>& a,
                                        const std::array<double, 2>& b, double clearance_m);

/// The 1-D squared Euclidean distance transform of f (f = 0 at sites, a large number elsewhere),
/// written to d; v and z are scratch of size n and n + 1. Exposed for tests.
void squared_distance_transform_1d(const double* f, int n, double* d, int* v, double* z);

}  // namespace flatnav
