#pragma once
// What bridge.cpp and laser.cpp share: the conversion of a map message's cells, and the obstacle
// layer's insides (the planner builds worlds from them). Not installed.

#include <memory>
#include <optional>
#include <string>

#include "flatnav/maps/clearance.hpp"
#include "flatnav/maps/obstacle_layer.hpp"
#include "flatnav/maps/occupancy_grid.hpp"
#include "flatnav/ros/bridge.hpp"
#include "flatnav/ros/laser.hpp"

namespace flatnav::ros_bridge {

namespace detail {
/// The grid (cells classified with map_server's trinary thresholds), or why a message cannot be one.
std::optional<std::string> to_grid(const GridData& g, OccupancyGrid& out);
}  // namespace detail

struct ObstacleLayer::Impl {
  std::unique_ptr<::flatnav::ObstacleLayer> layer;  // null: the static map was refused
  std::unique_ptr<ClearanceField> field;            // of layer->grid() once the changes are applied
};

}  // namespace flatnav::ros_bridge
