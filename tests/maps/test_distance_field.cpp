#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "flatnav/io/map_readers.hpp"
#include "flatnav/maps/distance_field.hpp"
#include "maps_test_support.hpp"

namespace flatnav {
namespace {

TEST(DistanceField, MatchesMovingAiOptimalLengthsOnArena) {
  const std::string map = test::data_map("arena.map"), scen = test::data_map("arena.map.scen");
  const OccupancyGrid grid = read_moving_ai(map, 1.0);
  const auto passable = passable_cells(grid);
  std::ifstream in(scen);
  std::string line;
  std::getline(in, line);  // version
  int checked = 0;
  while (std::getline(in, line)) {
    std::istringstream row(line);
    int bucket, w, h, sx, sy, gx, gy;
    std::string name;
    double optimal;
    if (!(row >> bucket >> name >> w >> h >> sx >> sy >> gx >> gy >> optimal)) continue;
    // Scenario y grows downwards; grid rows grow upwards.
    const DistanceField field = grid_distance_field(grid, passable, {gx, grid.height - 1 - gy});
    EXPECT_NEAR(field.at(sx, grid.height - 1 - sy), optimal, 1e-3) << line;
    ++checked;
  }
  EXPECT_EQ(checked, 160);
}

TEST(DistanceField, NoCornerCutting) {
  // Two blocked cells touching at a corner: the diagonal between them is closed.
  OccupancyGrid g = test::free_grid(3, 3, 1.0);
  g.at(1, 0) = Cell::kOccupied;
  g.at(0, 1) = Cell::kOccupied;
  const DistanceField f = grid_distance_field(g, passable_cells(g), {1, 1});
  EXPECT_TRUE(std::isinf(f.at(0, 0)));  // (0,0) is sealed off
  EXPECT_NEAR(f.at(2, 2), std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(f.at(2, 0), 2.0, 1e-12);  // the diagonal needs (1, 0), which is blocked: two straight steps
}

TEST(DistanceField, ScalesByResolutionAndStopsAtWalls) {
  OccupancyGrid g = test::free_grid(5, 1, 0.25);
  g.at(3, 0) = Cell::kOccupied;
  const DistanceField f = grid_distance_field(g, passable_cells(g), {0, 0});
  EXPECT_DOUBLE_EQ(f.at(2, 0), 0.5);
  EXPECT_TRUE(std::isinf(f.at(4, 0)));
  const DistanceField blocked = grid_distance_field(g, passable_cells(g), {3, 0});
  EXPECT_TRUE(std::isinf(blocked.at(0, 0)));
}

}  // namespace
}  // namespace flatnav
