#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "flatnav/maps/clearance.hpp"
#include "maps_test_support.hpp"

namespace flatnav {
namespace {

/// Every distance, every exact query at each cell's centre and corner, and the maximum are those of
/// a field built afresh.
void expect_same_field(const ClearanceField& updated, const ClearanceField& fresh) {
  ASSERT_EQ(updated.width(), fresh.width());
  for (int iy = 0; iy < fresh.height(); ++iy) {
    for (int ix = 0; ix < fresh.width(); ++ix) {
      ASSERT_EQ(updated.cell_distance_m(ix, iy), fresh.cell_distance_m(ix, iy)) << ix << ", " << iy;
      const double x = fresh.origin_x_m() + (ix + 0.3) * fresh.resolution_m();
      const double y = fresh.origin_y_m() + (iy + 0.8) * fresh.resolution_m();
      ASSERT_EQ(updated.clearance_m(x, y, 0.5), fresh.clearance_m(x, y, 0.5)) << ix << ", " << iy;
    }
  }
  EXPECT_EQ(updated.max_clearance_m(), fresh.max_clearance_m());
}

// Small grids recompute whole rows; the long sparse ones mostly windows of them.
struct RandomCase {
  int width, height;
  double density;
};

TEST(ClearanceUpdate, EqualsAFieldBuiltAfreshAfterRandomChanges) {
  for (const RandomCase& c : {RandomCase{61, 37, 0.05}, RandomCase{401, 23, 0.03}, RandomCase{601, 31, 0.005}}) {
    for (unsigned seed : {1u, 2u, 3u, 4u}) {
      for (bool unknown_blocks : {true, false}) {
        std::mt19937 rng(seed);
        OccupancyGrid grid = test::free_grid(c.width, c.height, 0.05);
        std::bernoulli_distribution blocked(c.density);
        for (Cell& c : grid.cells) c = blocked(rng) ? Cell::kOccupied : blocked(rng) ? Cell::kUnknown : Cell::kFree;
        ClearanceField field(grid, unknown_blocks);
        std::uniform_int_distribution<int> x(0, grid.width - 1), y(0, grid.height - 1), kind(0, 2);
        for (int round = 0; round < 6; ++round) {
          std::vector<CellIndex> changed;
          const int count = round == 0 ? 1 : 10 * round;  // one cell, then more and more
          for (int i = 0; i < count; ++i) {
            const CellIndex c{x(rng), y(rng)};
            grid.at(c.ix, c.iy) = static_cast<Cell>(kind(rng));
            changed.push_back(c);
          }
          changed.push_back(changed.front());    // repeats do no harm
          changed.push_back({-3, grid.height});  // nor cells off the grid
          const int rows = field.update(grid, changed);
          EXPECT_LE(rows, grid.height);
          expect_same_field(field, ClearanceField(grid, unknown_blocks));
        }
      }
    }
  }
}

TEST(ClearanceUpdate, RecomputesOnlyTheRowsAChangeReaches) {
  // Walls at rows 10 and 20 bound the column of a new obstacle at row 15. Its column's vertical
  // distances were 1 2 3 4 5 4 3 2 1 over rows 11 to 19 and are 1 2 2 1 0 1 2 2 1: rows 13 to 17
  // change, and only they are recomputed.
  OccupancyGrid grid = test::free_grid(40, 40, 0.05);
  for (int ix = 0; ix < grid.width; ++ix) grid.at(ix, 10) = grid.at(ix, 20) = Cell::kOccupied;
  ClearanceField field(grid);
  grid.at(17, 15) = Cell::kOccupied;
  EXPECT_EQ(field.update(grid, {{17, 15}}), 5);
  expect_same_field(field, ClearanceField(grid));
  EXPECT_EQ(field.update(grid, {{17, 15}}), 0);  // listed, but it did not change
}

TEST(ClearanceUpdate, ACopyIsIndependent) {
  OccupancyGrid grid = test::free_grid(30, 20, 0.05);
  const ClearanceField original(grid);
  ClearanceField copy = original.copy();
  expect_same_field(copy, original);
  grid.at(5, 5) = Cell::kOccupied;
  copy.update(grid, {{5, 5}});
  EXPECT_EQ(copy.cell_distance_m(5, 5), 0.0f);
  EXPECT_GT(original.cell_distance_m(5, 5), 0.0f);
  expect_same_field(copy, ClearanceField(grid));
}

}  // namespace
}  // namespace flatnav
