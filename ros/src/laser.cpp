#include "flatnav/ros/laser.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

#include "bridge_detail.hpp"
#include "flatnav/maps/clearance.hpp"
#include "flatnav/maps/obstacle_layer.hpp"

namespace flatnav::ros_bridge {

std::vector<float> simulate_scan(const GridData& grid, const std::vector<Circle>& circles, double x_m, double y_m,
                                 const ScanGeometry& scan, int beams) {
  OccupancyGrid occupied;
  if (detail::to_grid(grid, occupied))
    return std::vector<float>(std::size_t(std::max(0, beams)), float(scan.range_max_m));
  std::vector<Disc> discs;
  for (const Circle& c : circles) discs.push_back({{c.x_m, c.y_m}, c.radius_m});
  const ::flatnav::ScanGeometry geometry{scan.angle_min_rad, scan.increment_rad, scan.range_min_m, scan.range_max_m};
  std::vector<float> ranges = ::flatnav::simulate_scan(occupied, discs, {x_m, y_m}, 0.0, geometry,
                                                       static_cast<std::size_t>(std::max(0, beams)));
  if (ranges.empty()) ranges.assign(static_cast<std::size_t>(std::max(0, beams)), static_cast<float>(scan.range_max_m));
  return ranges;
}

ObstacleLayer::ObstacleLayer(const GridData& static_map) : impl_(std::make_unique<Impl>()) {
  OccupancyGrid grid;
  if (!detail::to_grid(static_map, grid)) {
    impl_->field = std::make_unique<ClearanceField>(grid);
    impl_->layer = std::make_unique<::flatnav::ObstacleLayer>(std::move(grid));
  }
}
ObstacleLayer::~ObstacleLayer() = default;
ObstacleLayer::ObstacleLayer(ObstacleLayer&&) noexcept = default;
ObstacleLayer& ObstacleLayer::operator=(ObstacleLayer&&) noexcept = default;

bool ObstacleLayer::integrate(double x_m, double y_m, double yaw_rad, const ScanGeometry& scan,
                              const std::vector<float>& ranges) {
  if (!impl_->layer) return false;
  const ::flatnav::ScanGeometry geometry{scan.angle_min_rad, scan.increment_rad, scan.range_min_m, scan.range_max_m};
  return impl_->layer->integrate({x_m, y_m}, yaw_rad, geometry, ranges.data(), ranges.size());
}

GridData ObstacleLayer::combined() const {
  GridData out;
  if (!impl_->layer) return out;
  const OccupancyGrid& g = impl_->layer->grid();
  out.width = g.width, out.height = g.height, out.resolution_m = g.resolution_m;
  out.origin_x_m = g.origin_x_m, out.origin_y_m = g.origin_y_m;
  out.data.resize(g.cells.size());
  for (std::size_t i = 0; i < g.cells.size(); ++i)
    out.data[i] = g.cells[i] == Cell::kOccupied ? std::int8_t{100}
                  : g.cells[i] == Cell::kFree   ? std::int8_t{0}
                                                : std::int8_t{-1};
  return out;
}

long ObstacleLayer::marked_cells() const { return impl_->layer ? impl_->layer->marked_cells() : 0; }

}  // namespace flatnav::ros_bridge
