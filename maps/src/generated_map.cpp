#include "flatnav/maps/generated_map.hpp"

#include <algorithm>
#include <cmath>
#include <random>

namespace flatnav {
namespace {

/// A free grid of the given size in metres, origin at (0, 0).
OccupancyGrid free_world(double width_m, double height_m, double resolution_m) {
  OccupancyGrid g;
  g.resolution_m = resolution_m;
  g.width = static_cast<int>(std::lround(width_m / resolution_m));
  g.height = static_cast<int>(std::lround(height_m / resolution_m));
  g.cells.assign(std::size_t(g.width) * g.height, Cell::kFree);
  return g;
}

/// Marks the world rectangle [x0, x1) x [y0, y1) with a cell value.
void fill(OccupancyGrid& g, double x0, double y0, double x1, double y1, Cell value) {
  const CellIndex lo = g.cell_of(x0, y0), hi = g.cell_of(x1 - 1e-9, y1 - 1e-9);
  for (int iy = std::max(0, lo.iy); iy <= std::min(g.height - 1, hi.iy); ++iy)
    for (int ix = std::max(0, lo.ix); ix <= std::min(g.width - 1, hi.ix); ++ix) g.at(ix, iy) = value;
}

}  // namespace

OccupancyGrid generated_room(unsigned seed, const GeneratedRoomOptions& o) {
  OccupancyGrid g = free_world(o.width_m, o.height_m, o.resolution_m);
  const int wall = std::max(1, static_cast<int>(std::lround(o.wall_m / o.resolution_m)));
  for (int iy = 0; iy < g.height; ++iy) {
    for (int ix = 0; ix < g.width; ++ix) {
      if (ix < wall || iy < wall || ix >= g.width - wall || iy >= g.height - wall) g.at(ix, iy) = Cell::kOccupied;
    }
  }
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> side(o.min_box_m, o.max_box_m), px(0.0, o.width_m), py(0.0, o.height_m);
  for (int b = 0; b < o.boxes; ++b) {
    const double w = side(rng), h = side(rng), x0 = px(rng), y0 = py(rng);
    const CellIndex lo = g.cell_of(x0, y0), hi = g.cell_of(x0 + w, y0 + h);
    for (int iy = std::max(0, lo.iy); iy <= std::min(g.height - 1, hi.iy); ++iy)
      for (int ix = std::max(0, lo.ix); ix <= std::min(g.width - 1, hi.ix); ++ix) g.at(ix, iy) = Cell::kOccupied;
  }
  return g;
}

OccupancyGrid generated_building(unsigned seed, const GeneratedBuildingOptions& o) {
  OccupancyGrid g = free_world(o.width_m, o.height_m, o.resolution_m);
  const double t = o.wall_m, room_w = o.width_m / o.rooms_x, room_h = o.height_m / o.rooms_y;
  fill(g, 0, 0, o.width_m, t, Cell::kOccupied);
  fill(g, 0, o.height_m - t, o.width_m, o.height_m, Cell::kOccupied);
  fill(g, 0, 0, t, o.height_m, Cell::kOccupied);
  fill(g, o.width_m - t, 0, o.width_m, o.height_m, Cell::kOccupied);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> door(o.min_door_m, o.max_door_m), unit(0.0, 1.0);
  // A door somewhere along a wall of this length, at least 0.5 m from its ends.
  auto door_span = [&](double length) {
    const double width = door(rng), start = 0.5 + unit(rng) * std::max(0.0, length - 1.0 - width);
    return std::pair{start, start + width};
  };
  for (int i = 1; i < o.rooms_x; ++i) {  // vertical walls, one door per room they separate
    const double x = i * room_w - t / 2;
    fill(g, x, 0, x + t, o.height_m, Cell::kOccupied);
    for (int j = 0; j < o.rooms_y; ++j) {
      const auto [a, b] = door_span(room_h);
      fill(g, x, j * room_h + a, x + t, j * room_h + b, Cell::kFree);
    }
  }
  for (int j = 1; j < o.rooms_y; ++j) {  // horizontal walls
    const double y = j * room_h - t / 2;
    fill(g, 0, y, o.width_m, y + t, Cell::kOccupied);
    for (int i = 0; i < o.rooms_x; ++i) {
      const auto [a, b] = door_span(room_w);
      fill(g, i * room_w + a, y, i * room_w + b, y + t, Cell::kFree);
    }
  }
  std::uniform_real_distribution<double> side(o.min_box_m, o.max_box_m);
  constexpr double kOffWalls_m = 0.9;
  for (int i = 0; i < o.rooms_x; ++i) {
    for (int j = 0; j < o.rooms_y; ++j) {
      for (int b = 0; b < o.boxes_per_room; ++b) {
        const double w = side(rng), h = side(rng);
        const double free_w = room_w - 2 * kOffWalls_m - w, free_h = room_h - 2 * kOffWalls_m - h;
        if (free_w <= 0 || free_h <= 0) continue;
        const double x0 = i * room_w + kOffWalls_m + unit(rng) * free_w,
                     y0 = j * room_h + kOffWalls_m + unit(rng) * free_h;
        fill(g, x0, y0, x0 + w, y0 + h, Cell::kOccupied);
      }
    }
  }
  return g;
}

}  // namespace flatnav
