#pragma once
// The clearance field: the exact Euclidean distance transform of the blocking
// cells (Felzenszwalb & Huttenlocher, linear time), in metres, and the round
// footprint check against it. Outside the map counts as blocked: a plan must
// stay on its map. A field follows a changing grid (obstacles a sensor sees) by
// update(), which recomputes only what the changed cells can reach.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "flatnav/maps/detail/zeroed_array.hpp"
#include "flatnav/maps/occupancy_grid.hpp"

namespace flatnav {

namespace detail {
struct MapCacheAccess;  // the map cache (io/map_cache.hpp) writes these arrays and maps them back
}  // namespace detail

class ClearanceField {
 public:
  /// Distances for `grid`; unknown cells block unless unknown_is_obstacle is false. The rows are
  /// computed on `threads` threads, the caller's among them: 1 (the default) starts none, as a
  /// process with a control thread to keep wants; a one-shot command may use every core.
  explicit ClearanceField(const OccupancyGrid& grid, bool unknown_is_obstacle = true, int threads = 1);
  ClearanceField(ClearanceField&&) noexcept = default;
  ClearanceField& operator=(ClearanceField&&) noexcept = default;
  /// A copy is explicit: it copies every array (about 8 bytes a cell), in the allocator's memory.
  [[nodiscard]] ClearanceField copy() const;

  /// Makes this field the one `grid` has, after the cells in `changed` changed whether they block
  /// (cells listed that did not change, repeats and cells off the grid cost little and do no harm).
  /// `grid` must have this field's size and origin, and every other cell must block as it did: the
  /// result is then exactly ClearanceField(grid, unknown_is_obstacle as built). It recomputes the
  /// changed columns' vertical distances, then only the rows where they changed. Returns how many
  /// rows it recomputed.
  int update(const OccupancyGrid& grid, const std::vector<CellIndex>& changed);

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

  /// Every cell's distance (cell_distance_m), row by row from row 0: width() x height() values.
  [[nodiscard]] const float* cell_distances_m() const { return distance_m_.data(); }
  [[nodiscard]] double max_clearance_m() const { return max_clearance_m_; }
  [[nodiscard]] int width() const { return width_; }
  [[nodiscard]] int height() const { return height_; }
  [[nodiscard]] double resolution_m() const { return resolution_m_; }
  [[nodiscard]] double origin_x_m() const { return origin_x_m_; }
  [[nodiscard]] double origin_y_m() const { return origin_y_m_; }

 private:
  friend struct detail::MapCacheAccess;
  ClearanceField() = default;
  /// Sets the cell size and its reciprocal, which the bounds multiply by (no division in a walk's chain).
  void set_resolution(double resolution_m) { resolution_m_ = resolution_m, per_cell_ = 1.0 / resolution_m; }
  int width_ = 0, height_ = 0;
  double resolution_m_ = 0.0, per_cell_ = 0.0, origin_x_m_ = 0.0, origin_y_m_ = 0.0;
  double max_clearance_m_ = 0.0;
  bool unknown_is_obstacle_ = true;
  // Per cell of the grid padded with a blocking ring, the distance in cells to the nearest blocking
  // cell of its column (phase one of the transform), capped at 65535: what update() starts from.
  detail::ZeroedArray<std::uint16_t> columns_;
  std::vector<float> row_max_m_;  // per row, its largest distance (max_clearance_m_ is theirs)
  // Large, and written once: in huge pages where the kernel allows them (one page fault per 2 MiB).
  detail::ZeroedArray<float> distance_m_;
  // Per cell, how many cells away the nearest blocking cell of its row is, leftwards and rightwards
  // (0 on a blocking cell; kNoBlockedCell when that side of the row has none; kFarBlockedCell when it
  // is that many cells away or more, and the row is scanned from there when a search reaches that far).
  // 2 bytes a cell (their pages are much of a map's set-up): the exact clearance's index.
  static constexpr std::uint8_t kNoBlockedCell = 0xFF, kFarBlockedCell = 0xFE;
  detail::ZeroedArray<std::uint8_t> blocked_left_, blocked_right_;
  /// Phase two and the row index of one row: arrays of the padded width, and the square roots table.
  struct RowScratch {
    std::vector<std::int64_t> f, d, z_num, z_den;
    std::vector<int> v;
    double resolution_m;
    std::vector<float> metres_of_squared;  // [d]: float(sqrt(d) * resolution_m), d < tabled_squares
    RowScratch(int padded_width, double resolution_m, std::size_t tabled_squares);
    /// A squared distance in cells, in metres: the same float as computing it.
    [[nodiscard]] float metres(std::int64_t squared_cells) const {
      return squared_cells < std::int64_t(metres_of_squared.size())
                 ? metres_of_squared[std::size_t(squared_cells)]
                 : static_cast<float>(std::sqrt(double(squared_cells)) * resolution_m);
    }
  };
  /// The 1-D transform of scratch.f[0, n) into scratch.d.
  static void squared_distance_transform(RowScratch& scratch, int n);
  void compute_row(int iy, RowScratch& scratch);
  void index_row(int iy);
  /// The map columns of a row whose vertical distances changed; none while first > last.
  struct ColumnSpan {
    int first = std::numeric_limits<int>::max(), last = -1;
  };
  /// Recomputes column ix (of the map) of columns_ from `grid`, widening in `changed_rows` the spans
  /// of the map rows where it changed.
  void recompute_column(const OccupancyGrid& grid, int ix, std::vector<ColumnSpan>& changed_rows);
  /// Phase two of row iy over a window around its changed columns only; false, with the row
  /// unchanged, when the window cannot prove its distances exact (then the whole row is recomputed).
  bool update_row_window(int iy, const ColumnSpan& changed, RowScratch& scratch);
};

/// True when every point of the straight line from a to b (sampled at half a cell) has at least
/// `clearance_m` of exact clearance. Samples that a clearance found along the way already vouches
/// for are passed over: the answer is that of checking every one.
[[nodiscard]] bool line_keeps_clearance(const ClearanceField& field, const std::array<double, 2>& a,
                                        const std::array<double, 2>& b, double clearance_m);

/// The 1-D squared Euclidean distance transform of f, d[q] = min over p of (q - p)^2 + f[p], exact.
/// v, z_num and z_den are scratch of size n. Precondition: 0 <= f[p] <= 2^40 and 1 <= n <= 2^20 (the
/// products stay within 64 bits). Exposed for tests.
void squared_distance_transform_1d(const std::int64_t* f, int n, std::int64_t* d, int* v, std::int64_t* z_num,
                                   std::int64_t* z_den);

// The bounds are the collision walk's inner loop: defined here, so that the walk inlines them.
inline double ClearanceField::clearance_lower_bound_m(double x_m, double y_m) const {
  const double fx = (x_m - origin_x_m_) * per_cell_, fy = (y_m - origin_y_m_) * per_cell_;
  if (!(fx >= 0.0 && fy >= 0.0 && fx < width_ && fy < height_)) return 0.0;
  const int ix = static_cast<int>(fx), iy = static_cast<int>(fy);
  const double ox = fx - (ix + 0.5), oy = fy - (iy + 0.5);  // sqrt, not hypot: this is the checks' inner loop
  const double offset = std::sqrt(ox * ox + oy * oy) * resolution_m_;
  const double bound = cell_distance_m(ix, iy) - offset - resolution_m_ * M_SQRT1_2;
  return std::max(0.0, bound);
}

inline double ClearanceField::clearance_upper_bound_m(double x_m, double y_m) const {
  const double fx = (x_m - origin_x_m_) * per_cell_, fy = (y_m - origin_y_m_) * per_cell_;
  if (!(fx >= 0.0 && fy >= 0.0 && fx < width_ && fy < height_)) return 0.0;
  const int ix = static_cast<int>(fx), iy = static_cast<int>(fy);
  const double ox = fx - (ix + 0.5), oy = fy - (iy + 0.5);
  const double d = cell_distance_m(ix, iy);
  return d == 0.0f ? 0.0 : d + std::sqrt(ox * ox + oy * oy) * resolution_m_ - 0.5 * resolution_m_;
}

}  // namespace flatnav
