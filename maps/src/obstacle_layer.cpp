#include "flatnav/maps/obstacle_layer.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

namespace flatnav {
namespace {

/// Walks the cells a ray from (x0, y0) along the unit (dx, dy) crosses, in order, calling
/// visit(ix, iy, entry_m) with the distance at which the ray enters each, until visit returns false,
/// the ray passes length_m or it leaves the grid for good (Amanatides & Woo).
template <typename Visit>
void walk_cells(const OccupancyGrid& grid, double x0, double y0, double dx, double dy, double length_m, Visit visit) {
  const double res = grid.resolution_m;
  const double fx = (x0 - grid.origin_x_m) / res, fy = (y0 - grid.origin_y_m) / res;
  int ix = static_cast<int>(std::floor(fx)), iy = static_cast<int>(std::floor(fy));
  const int step_x = dx > 0.0 ? 1 : -1, step_y = dy > 0.0 ? 1 : -1;
  constexpr double kNever = std::numeric_limits<double>::infinity();
  // Distances (m) along the ray to the next vertical and horizontal cell border, and between them.
  const double delta_x = dx != 0.0 ? res / std::abs(dx) : kNever, delta_y = dy != 0.0 ? res / std::abs(dy) : kNever;
  double next_x = dx != 0.0 ? ((dx > 0.0 ? ix + 1 - fx : fx - ix) * res) / std::abs(dx) : kNever;
  double next_y = dy != 0.0 ? ((dy > 0.0 ? iy + 1 - fy : fy - iy) * res) / std::abs(dy) : kNever;
  double entry_m = 0.0;
  while (entry_m < length_m) {
    if (grid.contains(ix, iy)) {
      if (!visit(ix, iy, entry_m)) return;
    } else if ((ix < 0 && step_x < 0) || (iy < 0 && step_y < 0) || (ix >= grid.width && step_x > 0) ||
               (iy >= grid.height && step_y > 0)) {
      return;
    }
    if (next_x < next_y)
      entry_m = next_x, next_x += delta_x, ix += step_x;
    else
      entry_m = next_y, next_y += delta_y, iy += step_y;
  }
}

bool finite_scan(const std::array<double, 2>& p, double yaw, const ScanGeometry& scan) {
  return std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(yaw) && std::isfinite(scan.angle_min_rad) &&
         std::isfinite(scan.increment_rad) && std::isfinite(scan.range_min_m) && std::isfinite(scan.range_max_m);
}

/// The nearest distance >= 0 along the unit (dx, dy) from p to the disc; infinity when it misses.
double disc_hit_m(const Disc& disc, const std::array<double, 2>& p, double dx, double dy) {
  const double ox = p[0] - disc.p_W_m[0], oy = p[1] - disc.p_W_m[1];
  const double b = ox * dx + oy * dy, q = ox * ox + oy * oy - disc.radius_m * disc.radius_m;
  if (q <= 0.0) return 0.0;  // inside
  const double disc_squared = b * b - q;
  if (disc_squared < 0.0) return std::numeric_limits<double>::infinity();
  const double near = -b - std::sqrt(disc_squared);
  return near >= 0.0 ? near : std::numeric_limits<double>::infinity();
}

}  // namespace

std::vector<float> simulate_scan(const OccupancyGrid& grid, const std::vector<Disc>& discs,
                                 const std::array<double, 2>& p_WS_m, double yaw_WS_rad, const ScanGeometry& scan,
                                 std::size_t beams) {
  if (!finite_scan(p_WS_m, yaw_WS_rad, scan) || !(grid.resolution_m > 0.0)) return {};
  std::vector<float> ranges(beams, static_cast<float>(scan.range_max_m));
  for (std::size_t i = 0; i < beams; ++i) {
    const double angle = yaw_WS_rad + scan.angle_min_rad + static_cast<double>(i) * scan.increment_rad;
    const double dx = std::cos(angle), dy = std::sin(angle);
    double range = scan.range_max_m;
    for (const Disc& disc : discs) range = std::min(range, disc_hit_m(disc, p_WS_m, dx, dy));
    walk_cells(grid, p_WS_m[0], p_WS_m[1], dx, dy, range, [&](int ix, int iy, double entry_m) {
      if (grid.at(ix, iy) != Cell::kOccupied) return true;
      range = std::min(range, entry_m);
      return false;
    });
    ranges[i] = static_cast<float>(range);
  }
  return ranges;
}

ObstacleLayer::ObstacleLayer(OccupancyGrid static_map)
    : grid_(std::move(static_map)),
      static_(grid_.cells),
      marked_cell_(grid_.cells.size(), 0),
      listed_(grid_.cells.size(), 0) {}

bool ObstacleLayer::by_static_obstacle(std::size_t cell) const {
  const int ix = static_cast<int>(cell % std::size_t(grid_.width)),
            iy = static_cast<int>(cell / std::size_t(grid_.width));
  for (int y = std::max(0, iy - 1); y <= std::min(grid_.height - 1, iy + 1); ++y)
    for (int x = std::max(0, ix - 1); x <= std::min(grid_.width - 1, ix + 1); ++x)
      if (static_[std::size_t(y) * grid_.width + x] == Cell::kOccupied) return true;
  return false;
}

void ObstacleLayer::set(std::size_t cell, bool marked) {
  marked_cell_[cell] = marked ? 1 : 0;
  grid_.cells[cell] = marked ? Cell::kOccupied : static_[cell];
  marked_ += marked ? 1 : -1;
  ++cell_changes_;
  if (!std::exchange(listed_[cell], std::uint8_t{1}))
    changes_.push_back(
        {static_cast<int>(cell % std::size_t(grid_.width)), static_cast<int>(cell / std::size_t(grid_.width))});
}

std::vector<CellIndex> ObstacleLayer::take_changes() {
  for (const CellIndex& c : changes_) listed_[std::size_t(c.iy) * grid_.width + c.ix] = 0;
  return std::exchange(changes_, {});
}

void ObstacleLayer::clear_along(double x0, double y0, double dx, double dy, double length_m, std::size_t keep) {
  walk_cells(grid_, x0, y0, dx, dy, length_m, [&](int ix, int iy, double) {
    const std::size_t cell = std::size_t(iy) * grid_.width + ix;
    if (marked_cell_[cell] && cell != keep) set(cell, false);
    return true;
  });
}

bool ObstacleLayer::integrate(const std::array<double, 2>& p_WS_m, double yaw_WS_rad, const ScanGeometry& scan,
                              const float* ranges, std::size_t beams) {
  if (!finite_scan(p_WS_m, yaw_WS_rad, scan) || !(scan.range_max_m > 0.0) || !(grid_.resolution_m > 0.0) ||
      ranges == nullptr)
    return false;
  const long before = cell_changes_;
  const double max_m = std::min(scan.range_max_m, 1e3);
  for (std::size_t i = 0; i < beams; ++i) {
    const double angle = yaw_WS_rad + scan.angle_min_rad + static_cast<double>(i) * scan.increment_rad;
    const double dx = std::cos(angle), dy = std::sin(angle);
    const double r = ranges[i];
    const bool hit = std::isfinite(r) && r >= scan.range_min_m && r < scan.range_max_m;
    std::size_t end_cell = std::numeric_limits<std::size_t>::max();
    if (hit) {
      const CellIndex end = grid_.cell_of(p_WS_m[0] + r * dx, p_WS_m[1] + r * dy);
      if (grid_.contains(end.ix, end.iy)) end_cell = std::size_t(end.iy) * grid_.width + end.ix;
    }
    clear_along(p_WS_m[0], p_WS_m[1], dx, dy, hit ? r - grid_.resolution_m : max_m, end_cell);
    if (end_cell != std::numeric_limits<std::size_t>::max() && !marked_cell_[end_cell] && !by_static_obstacle(end_cell))
      set(end_cell, true);
  }
  return cell_changes_ != before;
}

}  // namespace flatnav
