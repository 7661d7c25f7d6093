#pragma once
// Generated worlds for tests and campaigns: a walled room with boxes (shelves,
// pillars) placed at random, reproducible from a seed.

#include "flatnav/maps/occupancy_grid.hpp"

namespace flatnav {

struct GeneratedRoomOptions {
  double width_m = 30.0, height_m = 20.0;
  double resolution_m = 0.05;
  int boxes = 25;
  double min_box_m = 0.4, max_box_m = 3.0;  ///< Side lengths.
  double wall_m = 0.2;                      ///< Thickness of the outer wall.
};

/// The room: outer wall, free inside, `boxes` axis-aligned occupied rectangles at seeded random places.
[[nodiscard]] OccupancyGrid generated_room(unsigned seed, const GeneratedRoomOptions& options = {});

}  // namespace flatnav
