#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>

#include "flatnav/maps/distance_field.hpp"
#include "flatnav/maps/footprint_grid.hpp"
#include "flatnav/maps/generated_map.hpp"
#include "maps_test_support.hpp"

namespace flatnav {
namespace {

OccupancyGrid cluttered(unsigned seed) {
  std::mt19937 rng(seed);
  std::bernoulli_distribution blocked(0.003);
  OccupancyGrid g = test::free_grid(120, 90, 0.05);
  g.origin_x_m = -2.0;
  for (Cell& c : g.cells) c = blocked(rng) ? Cell::kOccupied : Cell::kFree;
  return g;
}

TEST(FootprintGrid, FreeCellsAreThoseWhoseCentreTheFootprintClearsExactly) {
  const OccupancyGrid g = cluttered(1);
  const ClearanceField field(g);
  const FootprintGrid grid(field, 0.25, 1e-3);
  int free = 0;
  for (int iy = 0; iy < g.height; ++iy) {
    for (int ix = 0; ix < g.width; ++ix) {
      const bool expected = field.clearance_m(g.center_x_m(ix), g.center_y_m(iy), 1.0) > 0.25 + 1e-3;
      ASSERT_EQ(grid.free(ix, iy), expected) << ix << "," << iy;
      free += expected;
    }
  }
  EXPECT_GT(free, 100);
  EXPECT_LT(free, g.width * g.height);
}

TEST(FootprintGrid, GoalDistanceEqualsTheFullDijkstraWhereverItIsAsked) {
  const OccupancyGrid g = cluttered(2);
  const ClearanceField field(g);
  const FootprintGrid grid(field, 0.25, 1e-3);
  std::vector<std::uint8_t> passable(g.cells.size());
  for (int iy = 0; iy < g.height; ++iy)
    for (int ix = 0; ix < g.width; ++ix) passable[grid.index(ix, iy)] = grid.free(ix, iy);
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> ux(0, g.width - 1), uy(0, g.height - 1);
  int compared = 0;
  for (int trial = 0; trial < 5; ++trial) {
    CellIndex goal{ux(rng), uy(rng)};
    while (!grid.free(goal.ix, goal.iy)) goal = {ux(rng), uy(rng)};
    const DistanceField full = grid_distance_field(g, passable, goal);
    const auto goal_m = grid.center_m(goal.ix, goal.iy);
    GoalDistance lazy(grid, goal_m, grid.center_m(ux(rng), uy(rng)));
    for (int q = 0; q < 200; ++q) {
      const CellIndex c{ux(rng), uy(rng)};
      const double expected = grid.free(c.ix, c.iy) ? full.at(c.ix, c.iy) : DistanceField::unreachable();
      const double got = lazy.cell_distance_m(c);
      if (std::isfinite(expected)) {
        ASSERT_NEAR(got, expected, 1e-4) << c.ix << "," << c.iy;
        ++compared;
      } else {
        ASSERT_FALSE(std::isfinite(got));
      }
    }
  }
  EXPECT_GT(compared, 300);
}

TEST(FootprintGrid, ASettledDistanceIsTheDistanceWhereSettledAndSettlesNothing) {
  const OccupancyGrid g = cluttered(4);
  const ClearanceField field(g);
  const FootprintGrid grid(field, 0.25, 1e-3);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> ux(g.origin_x_m, g.origin_x_m + g.width * g.resolution_m),
      uy(g.origin_y_m, g.origin_y_m + g.height * g.resolution_m);
  GoalDistance distance(grid, {0.5, 2.0}, {3.0, 2.0});
  int answered = 0, unanswered = 0;
  for (int q = 0; q < 400; ++q) {
    const double x = ux(rng), y = uy(rng);
    const long settled_before = distance.settled_cells();
    const std::optional<double> peeked = distance.settled_distance_m(x, y);
    ASSERT_EQ(distance.settled_cells(), settled_before);
    const double asked = distance.distance_m(x, y);  // settles it, where it can be reached
    if (peeked) {
      ASSERT_DOUBLE_EQ(*peeked, asked) << x << "," << y;
      ++answered;
    } else {
      ++unanswered;
    }
    // Once asked, a point on a free cell reads as settled, at the same distance.
    const CellIndex c = grid.cell_of(x, y);
    if (grid.free(c.ix, c.iy) && std::isfinite(asked)) {
      const std::optional<double> again = distance.settled_distance_m(x, y);
      ASSERT_TRUE(again.has_value()) << x << "," << y;
      ASSERT_DOUBLE_EQ(*again, asked);
    }
  }
  EXPECT_GT(answered, 50);
  EXPECT_GT(unanswered, 50);
}

TEST(FootprintGrid, ThePathDescendsThroughFreeCellsToTheGoal) {
  const OccupancyGrid g = generated_building(3);
  const ClearanceField field(g);
  const FootprintGrid grid(field, 0.25, 1e-3);
  const std::array<double, 2> start{2.0, 2.0}, goal{27.5, 17.5};
  GoalDistance distance(grid, goal, start);
  const auto path = distance.path_from(start[0], start[1]);
  ASSERT_GE(path.size(), 3u);
  double length = 0.0;
  for (std::size_t i = 0; i + 1 < path.size(); ++i) {
    const double step = std::hypot(path[i + 1][0] - path[i][0], path[i + 1][1] - path[i][1]);
    if (i + 2 < path.size()) {
      EXPECT_LE(step, g.resolution_m * M_SQRT2 + 1e-9);  // neighbouring cells
      const CellIndex c = grid.cell_of(path[i + 1][0], path[i + 1][1]);
      EXPECT_TRUE(grid.free(c.ix, c.iy));
    }
    length += step;
  }
  EXPECT_EQ(path.back(), goal);
  EXPECT_NEAR(length, distance.distance_m(start[0], start[1]), 2 * g.resolution_m);
  EXPECT_GT(length, std::hypot(goal[0] - start[0], goal[1] - start[1]));  // through the doors
  // Lazy: the search settled the corridor between start and goal, not the whole building.
  EXPECT_LT(distance.settled_cells(), long(g.width) * g.height / 2);
}

TEST(FootprintGrid, AWeightedPathSettlesFewerCellsAndIsWithinItsWeightOfTheShortest) {
  for (unsigned seed : {3u, 5u, 8u}) {
    const OccupancyGrid g = generated_building(seed);
    const ClearanceField field(g);
    const FootprintGrid grid(field, 0.25, 1e-3);
    const std::array<double, 2> start{2.0, 2.0}, goal{27.5, 17.5};
    GoalDistance exact(grid, goal, start);
    ClearanceCost weighted_search;
    weighted_search.field = nullptr, weighted_search.heuristic_weight = 1.5;
    GoalDistance weighted(grid, goal, start, nullptr, weighted_search);
    const auto path = weighted.path_from(start[0], start[1]);
    ASSERT_GE(path.size(), 3u) << seed;
    double length = 0.0;
    for (std::size_t i = 0; i + 1 < path.size(); ++i) {
      const double step = std::hypot(path[i + 1][0] - path[i][0], path[i + 1][1] - path[i][1]);
      if (i + 2 < path.size()) {
        ASSERT_LE(step, g.resolution_m * M_SQRT2 + 1e-9) << seed;
        const CellIndex c = grid.cell_of(path[i + 1][0], path[i + 1][1]);
        ASSERT_TRUE(grid.free(c.ix, c.iy)) << seed;
      }
      length += step;
    }
    EXPECT_EQ(path.back(), goal);
    const double shortest = exact.distance_m(start[0], start[1]);
    EXPECT_LE(length, 1.5 * shortest + 2 * g.resolution_m) << seed;
    EXPECT_LT(weighted.settled_cells(), exact.settled_cells()) << seed;
    EXPECT_FALSE(weighted.searches(goal, {}));  // not the exact distances a plain search would reuse
  }
}

/// Components by a flood fill over every allowed move (diagonals too), numbered in the order of
/// their first cells in scan order: what FootprintGrid's labels must be.
std::vector<int> flood_fill_labels(const FootprintGrid& grid) {
  std::vector<int> labels(std::size_t(grid.width()) * grid.height(), 0);
  int next = 0;
  std::vector<CellIndex> stack;
  for (int iy = 0; iy < grid.height(); ++iy) {
    for (int ix = 0; ix < grid.width(); ++ix) {
      if (!grid.free(ix, iy) || labels[grid.index(ix, iy)] != 0) continue;
      labels[grid.index(ix, iy)] = ++next;
      stack.push_back({ix, iy});
      while (!stack.empty()) {
        const CellIndex c = stack.back();
        stack.pop_back();
        const std::uint8_t moves = grid.moves(grid.index(c.ix, c.iy));
        for (int d = 0; d < 8; ++d) {
          if (!(moves & (1u << d))) continue;
          const CellIndex n{c.ix + kGridDx[d], c.iy + kGridDy[d]};
          if (labels[grid.index(n.ix, n.iy)] != 0) continue;
          labels[grid.index(n.ix, n.iy)] = next;
          stack.push_back(n);
        }
      }
    }
  }
  return labels;
}

TEST(FootprintGrid, ComponentsAreTheFloodFillsOfTheMovesNumberedInScanOrder) {
  const auto expect_flood_fill_labels = [](const FootprintGrid& grid, const std::string& which) {
    const std::vector<int> expected = flood_fill_labels(grid);
    for (int iy = 0; iy < grid.height(); ++iy)
      for (int ix = 0; ix < grid.width(); ++ix)
        ASSERT_EQ(grid.component(ix, iy), expected[grid.index(ix, iy)]) << which << " cell " << ix << "," << iy;
  };
  for (unsigned seed = 1; seed <= 6; ++seed) {
    std::mt19937 rng(seed);
    std::bernoulli_distribution blocked(0.02 + 0.01 * seed);
    OccupancyGrid g = test::free_grid(150, 110, 0.05);
    for (Cell& c : g.cells) c = blocked(rng) ? Cell::kOccupied : Cell::kFree;
    const ClearanceField field(g);
    const FootprintGrid fine(field, 0.12, 1e-3);
    const std::vector<int> fine_labels = flood_fill_labels(fine);
    EXPECT_GT(*std::max_element(fine_labels.begin(), fine_labels.end()), 3) << seed;  // several components
    expect_flood_fill_labels(fine, "seed " + std::to_string(seed) + " fine");
    for (const int block : {2, 3, 6})
      expect_flood_fill_labels(fine.coarsened(block),
                               "seed " + std::to_string(seed) + " block " + std::to_string(block));
  }
}

TEST(FootprintGrid, AnotherComponentIsUnreachable) {
  OccupancyGrid g = test::free_grid(100, 40, 0.05);
  for (int iy = 0; iy < 40; ++iy) g.at(50, iy) = Cell::kOccupied;  // a wall across the map
  const ClearanceField field(g);
  const FootprintGrid grid(field, 0.25, 1e-3);
  EXPECT_NE(grid.component_near(1.0, 1.0), grid.component_near(4.0, 1.0));
  EXPECT_NE(grid.component_near(1.0, 1.0), 0);
  GoalDistance distance(grid, {4.0, 1.0}, {1.0, 1.0});
  EXPECT_FALSE(std::isfinite(distance.distance_m(1.0, 1.0)));
  EXPECT_TRUE(distance.path_from(1.0, 1.0).empty());
}

TEST(FootprintGrid, ARestartedGoalDistanceAnswersAsAFreshOne) {
  const OccupancyGrid g = cluttered(4);
  const ClearanceField field(g);
  const FootprintGrid grid(field, 0.25, 1e-3);
  const ClearanceCost cost{&field, 0.3, 1.0};
  GoalDistance reused(grid);
  std::mt19937 rng(5);
  std::uniform_int_distribution<int> ux(0, g.width - 1), uy(0, g.height - 1);
  int compared = 0;
  for (int trial = 0; trial < 6; ++trial) {
    const std::array<double, 2> goal = grid.center_m(ux(rng), uy(rng)), toward = grid.center_m(ux(rng), uy(rng));
    const ClearanceCost c = trial % 2 ? cost : ClearanceCost{nullptr};  // the cost changes between queries too
    reused.restart(goal, toward, nullptr, c);
    GoalDistance fresh(grid, goal, toward, nullptr, c);
    EXPECT_TRUE(reused.searches(goal, c));
    for (int i = 0; i < 40; ++i) {
      const CellIndex cell{ux(rng), uy(rng)};
      const double a = reused.cell_distance_m(cell), b = fresh.cell_distance_m(cell);
      if (std::isinf(b)) {
        EXPECT_TRUE(std::isinf(a));
      } else {
        EXPECT_DOUBLE_EQ(a, b);
        ++compared;
      }
    }
  }
  EXPECT_GT(compared, 100);
}

TEST(FootprintGrid, AGoalDistancePastItsDeadlineStopsAndResumesExactly) {
  const OccupancyGrid g = cluttered(6);
  const ClearanceField field(g);
  const FootprintGrid grid(field, 0.25, 1e-3);
  const std::array<double, 2> goal = grid.center_m(5, 5), far = grid.center_m(g.width - 5, g.height - 5);
  GoalDistance full(grid, goal, far);
  const double expected = full.distance_m(far[0], far[1]);
  ASSERT_TRUE(std::isfinite(expected));
  GoalDistance late(grid, goal, far, nullptr, {}, Deadline(Deadline::Clock::now()));
  EXPECT_TRUE(std::isinf(late.distance_m(far[0], far[1])));
  EXPECT_TRUE(late.expired());
  late.set_deadline({});
  EXPECT_FALSE(late.expired());
  EXPECT_DOUBLE_EQ(late.distance_m(far[0], far[1]), expected);
  // The same goal, focused elsewhere by a later query, keeps its settled cells and stays exact.
  const std::array<double, 2> elsewhere = grid.center_m(g.width - 5, 5);
  EXPECT_TRUE(late.searches(goal, {}));
  // (Equal up to the float sums of equally short paths taken in another order.)
  EXPECT_NEAR(late.distance_m(elsewhere[0], elsewhere[1]),
              GoalDistance(grid, goal, elsewhere).distance_m(elsewhere[0], elsewhere[1]), 1e-5);
}

TEST(FootprintGrid, AGoalDistanceTurnedTowardEachAskedCellStaysExactWithACost) {
  const OccupancyGrid g = cluttered(7);
  const ClearanceField field(g);
  const FootprintGrid grid(field, 0.25, 1e-3);
  const ClearanceCost cost{&field, 0.3, 1.0};
  std::mt19937 rng(8);
  std::uniform_int_distribution<int> ux(0, g.width - 1), uy(0, g.height - 1);
  int compared = 0;
  for (int trial = 0; trial < 4; ++trial) {
    const std::array<double, 2> goal = grid.center_m(ux(rng), uy(rng));
    // One search asked cell after cell, far apart (each turns it), against a fresh one per cell.
    GoalDistance asked(grid, goal, grid.center_m(ux(rng), uy(rng)), nullptr, cost);
    for (int q = 0; q < 60; ++q) {
      const CellIndex c{ux(rng), uy(rng)};
      const double expected = GoalDistance(grid, goal, grid.center_m(c.ix, c.iy), nullptr, cost).cell_distance_m(c);
      const double got = asked.cell_distance_m(c);
      if (std::isinf(expected)) {
        ASSERT_TRUE(std::isinf(got));
        continue;
      }
      ASSERT_NEAR(got, expected, 1e-4) << c.ix << "," << c.iy;
      ++compared;
    }
  }
  EXPECT_GT(compared, 100);
}

TEST(FootprintGrid, ACellNearTheGoalAskedAfterAFarFocusSettlesFewCells) {
  // An open room: focused on the far end, the search settles a band along the room; a cell two
  // metres beside the goal, asked next, turns it there instead of widening that whole band.
  const OccupancyGrid g = test::free_grid(400, 200, 0.05);
  const ClearanceField field(g);
  const FootprintGrid grid(field, 0.25, 1e-3);
  const std::array<double, 2> goal = grid.center_m(20, 100), far = grid.center_m(380, 100);
  GoalDistance distance(grid, goal, far);
  ASSERT_NEAR(distance.distance_m(far[0], far[1]), 18.0, 1e-3);
  const long along = distance.settled_cells();
  const CellIndex beside{20, 140};
  EXPECT_NEAR(distance.cell_distance_m(beside), 2.0, 1e-4);
  // The cells between the goal and that cell, not the 40-cell-wide band of the room's length.
  EXPECT_LT(distance.settled_cells() - along, 40 * 40);
  EXPECT_GT(distance.settled_cells() - along, 0);
}

}  // namespace
}  // namespace flatnav
