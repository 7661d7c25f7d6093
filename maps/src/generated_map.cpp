#include "flatnav/maps/generated_map.hpp"

#include <algorithm>
#include <cmath>
#include <random>

namespace flatnav {

OccupancyGrid generated_room(unsigned seed, const GeneratedRoomOptions& o) {
  OccupancyGrid g;
  g.resolution_m = o.resolution_m;
  g.width = static_cast<int>(std::lround(o.width_m / o.resolution_m));
  g.height = static_cast<int>(std::lround(o.height_m / o.resolution_m));
  g.cells.assign(std::size_t(g.width) * g.height, Cell::kFree);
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

}  // namespace flatnav
