#pragma once
// Generated worlds for tests, benchmarks and campaigns, reproducible from a seed:
// a walled room with boxes (shelves, pillars) placed at random, and a building of
// rooms joined by doors.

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

struct GeneratedBuildingOptions {
  double width_m = 30.0, height_m = 20.0;
  double resolution_m = 0.05;
  int rooms_x = 4, rooms_y = 3;               ///< Rooms on a grid; every wall between two rooms has one door.
  double wall_m = 0.15;                       ///< Thickness of the walls, outer and inner.
  double min_door_m = 0.6, max_door_m = 1.3;  ///< Door widths, uniform.
  int boxes_per_room = 2;                     ///< Furniture, kept 0.9 m off the walls so no door is blocked.
  double min_box_m = 0.3, max_box_m = 1.5;
};

/// The building: outer walls, a grid of rooms, one door of random width at a random place in every
/// wall between neighbouring rooms (so every room is reachable for a footprint narrower than
/// min_door_m), and boxes inside the rooms.
[[nodiscard]] OccupancyGrid generated_building(unsigned seed, const GeneratedBuildingOptions& options = {});

}  // namespace flatnav
