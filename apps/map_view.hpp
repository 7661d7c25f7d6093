#pragma once
// The picture of a map: free cells shaded by clearance, occupied, unknown, a
// metre scale and axes in world metres; optionally paths drawn over it.

#include <string>
#include <vector>

#include "flatnav/maps/clearance.hpp"
#include "flatnav/maps/occupancy_grid.hpp"

namespace flatnav::apps {

struct MapPath {
  std::string label;
  std::string color;
  std::vector<double> xs, ys;  ///< World metres.
};

/// An SVG document of the map (at most ~1600 px of cells on the long side).
[[nodiscard]] std::string map_svg(const std::string& title, const OccupancyGrid& grid, const ClearanceField& field,
                                  double footprint_radius_m, const std::vector<MapPath>& paths = {});

}  // namespace flatnav::apps
