#pragma once
// The picture of a map: free cells shaded by clearance, occupied, unknown, a
// metre scale and axes in world metres; optionally paths drawn over it.

#include <string>
#include <vector>

#include "flatnav/maps/clearance.hpp"
#include "flatnav/maps/occupancy_grid.hpp"

namespace flatnav::io {

struct MapPath {
  std::string label;
  std::string color;
  std::vector<double> xs, ys;  ///< World metres.
  /// Optional, one per point: the line is coloured by value, blue at 0 to red at value_max, with a
  /// colour bar titled value_label in the legend.
  std::vector<double> values;
  double value_max = 1.0;
  std::string value_label;
  bool points = false;  ///< Dots at the points (e.g. the search's reach) instead of a line.
  double point_radius_px = 1.2;
  double width_px = 2.0;

  [[nodiscard]] static MapPath line(std::string label, std::string color) {
    MapPath path;
    path.label = std::move(label);
    path.color = std::move(color);
    return path;
  }
};

/// The colour of a value on the blue-green-yellow-red ramp of map paths (t in [0, 1]).
[[nodiscard]] std::string ramp_colour(double t);

/// An SVG document of the map (at most ~1600 px of cells on the long side).
[[nodiscard]] std::string map_svg(const std::string& title, const OccupancyGrid& grid, const ClearanceField& field,
                                  double footprint_radius_m, const std::vector<MapPath>& paths = {});

}  // namespace flatnav::io
