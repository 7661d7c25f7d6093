#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "flatnav/maps/clearance.hpp"
#include "flatnav/maps/obstacle_layer.hpp"
#include "maps_test_support.hpp"

namespace flatnav {
namespace {

// A 5 m x 5 m room at 5 cm with its walls on the rim, the sensor in its middle.
OccupancyGrid room() {
  OccupancyGrid grid = test::free_grid(100, 100, 0.05);
  for (int i = 0; i < 100; ++i) grid.at(i, 0) = grid.at(i, 99) = grid.at(0, i) = grid.at(99, i) = Cell::kOccupied;
  return grid;
}

constexpr std::array<double, 2> kCentre{2.5, 2.5};

ScanGeometry full_circle(int beams) { return {-M_PI, 2.0 * M_PI / beams, 0.05, 4.0}; }

TEST(SimulatedScan, MeasuresTheWallsAndTheDiscsExactly) {
  const OccupancyGrid grid = room();
  const ScanGeometry scan{0.0, M_PI / 2.0, 0.05, 4.0};  // east, north, west, south
  const std::vector<Disc> discs{{{3.5, 2.5}, 0.2}};
  const std::vector<float> r = simulate_scan(grid, discs, kCentre, 0.0, scan, 4);
  ASSERT_EQ(r.size(), 4u);
  EXPECT_NEAR(r[0], 0.8, 1e-6);   // the disc's rim, before the east wall
  EXPECT_NEAR(r[1], 2.45, 1e-6);  // the north wall's cells start at 4.95 m
  EXPECT_NEAR(r[2], 2.45, 1e-6);  // the west wall's end at 0.05 m
  EXPECT_NEAR(r[3], 2.45, 1e-6);
  const std::vector<float> turned = simulate_scan(grid, discs, kCentre, M_PI / 2.0, scan, 4);
  EXPECT_NEAR(turned[3], 0.8, 1e-6);  // turned a quarter: the disc is the fourth beam's
  const ScanGeometry short_range{0.0, M_PI / 2.0, 0.05, 1.0};
  EXPECT_EQ(simulate_scan(grid, {}, kCentre, 0.0, short_range, 1)[0], 1.0f);  // nothing within: range_max
  EXPECT_EQ(simulate_scan(grid, {}, {0.02, 2.5}, 0.0, scan, 1)[0], 0.0f);     // inside the west wall
  EXPECT_TRUE(simulate_scan(grid, {}, {NAN, 2.5}, 0.0, scan, 4).empty());
}

TEST(ObstacleLayer, AHitMarksItsEndCellAndAMissClearsIt) {
  ObstacleLayer layer(room());
  const ScanGeometry scan{0.0, 0.1, 0.05, 4.0};
  const std::vector<float> hit{1.0f};  // beam 0 along +x: the cell 1 m east of the sensor
  ASSERT_TRUE(layer.integrate(kCentre, 0.0, scan, hit.data(), hit.size()));
  const CellIndex end = layer.grid().cell_of(3.5, 2.5);
  EXPECT_EQ(layer.grid().at(end.ix, end.iy), Cell::kOccupied);
  EXPECT_EQ(layer.marked_cells(), 1);
  EXPECT_FALSE(layer.integrate(kCentre, 0.0, scan, hit.data(), hit.size()));  // seen again: nothing new
  const std::vector<float> miss{4.0f};                                        // range_max: no hit
  ASSERT_TRUE(layer.integrate(kCentre, 0.0, scan, miss.data(), miss.size()));
  EXPECT_EQ(layer.grid().at(end.ix, end.iy), Cell::kFree);
  EXPECT_EQ(layer.marked_cells(), 0);
  const std::vector<CellIndex> changes = layer.take_changes();
  ASSERT_EQ(changes.size(), 1u);  // marked and cleared: listed once
  EXPECT_EQ(changes[0], end);
  EXPECT_FALSE(layer.has_changes());
}

TEST(ObstacleLayer, TheYawTurnsTheBeamsAndTheStaticMapNeverChanges) {
  const OccupancyGrid static_map = room();
  ObstacleLayer layer(static_map);
  const ScanGeometry scan{0.0, 0.1, 0.05, 4.0};
  const std::vector<float> to_wall{2.45f};  // turned to +y, the beam ends in the north wall
  EXPECT_FALSE(layer.integrate(kCentre, M_PI / 2.0, scan, to_wall.data(), to_wall.size()));
  EXPECT_EQ(layer.marked_cells(), 0);
  const std::vector<float> through{4.0f};  // a miss passing the wall (a window): the wall stays
  layer.integrate(kCentre, M_PI / 2.0, scan, through.data(), through.size());
  EXPECT_EQ(layer.grid().cells, static_map.cells);
}

TEST(ObstacleLayer, BadPosesAndGeometriesChangeNothing) {
  ObstacleLayer layer(room());
  const std::vector<float> hit{1.0f};
  EXPECT_FALSE(layer.integrate({NAN, 2.5}, 0.0, {0.0, 0.1, 0.05, 4.0}, hit.data(), 1));
  EXPECT_FALSE(layer.integrate(kCentre, INFINITY, {0.0, 0.1, 0.05, 4.0}, hit.data(), 1));
  EXPECT_FALSE(layer.integrate(kCentre, 0.0, {0.0, NAN, 0.05, 4.0}, hit.data(), 1));
  EXPECT_FALSE(layer.integrate(kCentre, 0.0, {0.0, 0.1, 0.05, -1.0}, hit.data(), 1));
  EXPECT_FALSE(layer.integrate(kCentre, 0.0, {0.0, 0.1, 0.05, 4.0}, nullptr, 1));
  const std::vector<float> odd{NAN, -1.0f, 0.01f};  // not finite, negative, under range_min: no hits
  layer.integrate(kCentre, 0.0, {0.0, 0.1, 0.05, 4.0}, odd.data(), odd.size());
  EXPECT_EQ(layer.marked_cells(), 0);
  EXPECT_FALSE(layer.integrate({-50.0, 80.0}, 0.0, {0.0, 0.1, 0.05, 4.0}, hit.data(), 1));  // off the map
}

TEST(ObstacleLayer, TheFieldUpdatedFromItsChangesIsTheFieldOfItsGrid) {
  ObstacleLayer layer(room());
  ClearanceField field(layer.grid());
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> range(0.3f, 4.5f);  // some past range_max: misses
  const ScanGeometry scan = full_circle(720);
  for (int k = 0; k < 5; ++k) {
    std::vector<float> ranges(720);
    for (float& r : ranges) r = range(rng);
    const std::array<double, 2> p{kCentre[0] + 0.3 * k, kCentre[1] - 0.2 * k};
    layer.integrate(p, 0.1 * k, scan, ranges.data(), ranges.size());
    field.update(layer.grid(), layer.take_changes());
    const ClearanceField fresh(layer.grid());
    for (int iy = 0; iy < 100; ++iy)
      for (int ix = 0; ix < 100; ++ix) ASSERT_EQ(field.cell_distance_m(ix, iy), fresh.cell_distance_m(ix, iy));
  }
  EXPECT_GT(layer.marked_cells(), 0);
}

}  // namespace
}  // namespace flatnav
