#include "flatnav/maps/distance_field.hpp"

#include <cmath>

namespace flatnav {

std::vector<std::uint8_t> passable_cells(const OccupancyGrid& grid, bool unknown_is_obstacle) {
  std::vector<std::uint8_t> passable(grid.cells.size());
  for (std::size_t i = 0; i < grid.cells.size(); ++i) passable[i] = blocks(grid.cells[i], unknown_is_obstacle) ? 0 : 1;
  return passable;
}

std::vector<std::uint8_t> passable_for_footprint(const OccupancyGrid& grid, const ClearanceField& field,
                                                 double radius_m) {
  std::vector<std::uint8_t> passable(grid.cells.size());
  for (int iy = 0; iy < grid.height; ++iy) {
    for (int ix = 0; ix < grid.width; ++ix) {
      passable[std::size_t(iy) * grid.width + ix] =
          field.footprint_free(grid.center_x_m(ix), grid.center_y_m(iy), radius_m) ? 1 : 0;
    }
  }
  return passable;
}

DistanceField grid_distance_field(const OccupancyGrid& grid, const std::vector<std::uint8_t>& passable,
                                  CellIndex goal) {
  const int w = grid.width, h = grid.height;
  DistanceField field{w, h, grid.resolution_m, std::vector<double>(std::size_t(w) * h, DistanceField::unreachable())};
  if (!grid.contains(goal.ix, goal.iy) || !passable[std::size_t(goal.iy) * w + goal.ix]) return field;
  std::vector<double>& cost = field.distance_m;  // in cells until the end
  std::vector<std::uint8_t> done(cost.size(), 0);
  // Steps cost 1 or sqrt(2) < 2: a node in bucket b only feeds buckets b+1 and b+2.
  std::vector<int> buckets[3];
  const int start = goal.iy * w + goal.ix;
  cost[start] = 0.0;
  buckets[0].push_back(start);
  constexpr int kDx[8] = {1, -1, 0, 0, 1, 1, -1, -1};
  constexpr int kDy[8] = {0, 0, 1, -1, 1, -1, 1, -1};
  long bucket = 0;
  for (int empty_run = 0; empty_run < 3; ++bucket) {
    std::vector<int>& current = buckets[bucket % 3];
    if (current.empty()) {
      ++empty_run;
      continue;
    }
    empty_run = 0;
    for (std::size_t i = 0; i < current.size(); ++i) {
      const int node = current[i];
      if (done[node]) continue;
      done[node] = 1;
      const int x = node % w, y = node / w;
      const double base = cost[node];
      for (int d = 0; d < 8; ++d) {
        const int nx = x + kDx[d], ny = y + kDy[d];
        if (nx < 0 || ny < 0 || nx >= w || ny >= h) continue;
        const int next = ny * w + nx;
        if (!passable[next] || done[next]) continue;
        const bool diagonal = d >= 4;
        if (diagonal && (!passable[y * w + nx] || !passable[ny * w + x])) continue;  // no corner cutting
        const double candidate = base + (diagonal ? M_SQRT2 : 1.0);
        if (candidate < cost[next]) {
          cost[next] = candidate;
          buckets[static_cast<long>(candidate) % 3].push_back(next);
        }
      }
    }
    current.clear();
  }
  for (double& c : cost) c *= grid.resolution_m;
  return field;
}

}  // namespace flatnav
