#include "flatnav/ros/laser.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

namespace flatnav::ros_bridge {
namespace {

bool occupied(const GridData& g, long ix, long iy) {
  if (ix < 0 || iy < 0 || ix >= g.width || iy >= g.height) return false;
  return g.data[static_cast<std::size_t>(iy) * static_cast<std::size_t>(g.width) + static_cast<std::size_t>(ix)] >= 50;
}

/// The nearest positive distance along the unit direction (dx, dy) from (x, y) to the circle; inf if none.
double circle_hit_m(const Circle& c, double x, double y, double dx, double dy) {
  const double ox = x - c.x_m, oy = y - c.y_m;
  const double b = ox * dx + oy * dy, q = ox * ox + oy * oy - c.radius_m * c.radius_m;
  const double disc = b * b - q;
  if (disc < 0.0) return INFINITY;
  const double root = std::sqrt(disc), near = -b - root, far = -b + root;
  return near > 0.0 ? near : far > 0.0 && q < 0.0 ? 0.0 : INFINITY;
}

}  // namespace

std::vector<float> simulate_scan(const GridData& grid, const std::vector<Circle>& circles, double x_m, double y_m,
                                 const ScanGeometry& scan, int beams) {
  std::vector<float> ranges(static_cast<std::size_t>(std::max(0, beams)), static_cast<float>(scan.range_max_m));
  const double step_m = grid.resolution_m > 0.0 ? 0.1 * grid.resolution_m : 0.01;
  for (int i = 0; i < beams; ++i) {
    const double angle = scan.angle_min_rad + i * scan.increment_rad;
    const double dx = std::cos(angle), dy = std::sin(angle);
    double range = scan.range_max_m;
    for (const Circle& c : circles) range = std::min(range, circle_hit_m(c, x_m, y_m, dx, dy));
    for (double r = 0.0; r < range && grid.resolution_m > 0.0; r += step_m) {
      const double px = x_m + r * dx, py = y_m + r * dy;
      if (occupied(grid, static_cast<long>(std::floor((px - grid.origin_x_m) / grid.resolution_m)),
                   static_cast<long>(std::floor((py - grid.origin_y_m) / grid.resolution_m)))) {
        range = r;
        break;
      }
    }
    ranges[static_cast<std::size_t>(i)] = static_cast<float>(range);
  }
  return ranges;
}

ObstacleLayer::ObstacleLayer(GridData static_map) : static_(std::move(static_map)), marks_(static_.data.size(), 0) {}

bool ObstacleLayer::cell_of(double x_m, double y_m, std::size_t& index) const {
  if (!(static_.resolution_m > 0.0)) return false;
  const double fx = std::floor((x_m - static_.origin_x_m) / static_.resolution_m);
  const double fy = std::floor((y_m - static_.origin_y_m) / static_.resolution_m);
  if (!(fx >= 0.0 && fy >= 0.0 && fx < static_.width && fy < static_.height)) return false;
  index = static_cast<std::size_t>(fy) * static_cast<std::size_t>(static_.width) + static_cast<std::size_t>(fx);
  return true;
}

bool ObstacleLayer::integrate(double x_m, double y_m, double yaw_rad, const ScanGeometry& scan,
                              const std::vector<float>& ranges) {
  if (!std::isfinite(x_m) || !std::isfinite(y_m) || !std::isfinite(yaw_rad) || !(scan.range_max_m > 0.0)) return false;
  bool changed = false;
  const double step_m = 0.5 * static_.resolution_m;
  for (std::size_t i = 0; i < ranges.size(); ++i) {
    const double angle = yaw_rad + scan.angle_min_rad + static_cast<double>(i) * scan.increment_rad;
    const double dx = std::cos(angle), dy = std::sin(angle);
    const double r = ranges[i];
    const bool hit = std::isfinite(r) && r >= scan.range_min_m && r < scan.range_max_m;
    // A hit clears up to a cell short of its end: a neighbouring beam grazing a marked cell at the
    // obstacle's rim would otherwise clear it every other scan.
    const double clear_to = hit ? r - static_.resolution_m : std::min(scan.range_max_m, 1e3);
    std::size_t end_cell = static_cast<std::size_t>(-1);
    if (hit) cell_of(x_m + r * dx, y_m + r * dy, end_cell);
    for (double s = 0.0; s < clear_to; s += step_m) {  // the beam passed here: nothing there now
      std::size_t c = 0;
      if (!cell_of(x_m + s * dx, y_m + s * dy, c) || c == end_cell || !marks_[c]) continue;
      marks_[c] = 0, --marked_, changed = true;
    }
    if (hit && end_cell != static_cast<std::size_t>(-1) && !marks_[end_cell] && static_.data[end_cell] < 50) {
      marks_[end_cell] = 1, ++marked_, changed = true;
    }
  }
  return changed;
}

GridData ObstacleLayer::combined() const {
  GridData out = static_;
  for (std::size_t i = 0; i < marks_.size(); ++i)
    if (marks_[i]) out.data[i] = 100;
  return out;
}

}  // namespace flatnav::ros_bridge
