#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "flatnav/maps/clearance.hpp"
#include "maps_test_support.hpp"

namespace flatnav {
namespace {

OccupancyGrid random_grid(int w, int h, double density, unsigned seed) {
  std::mt19937 rng(seed);
  std::bernoulli_distribution blocked(density);
  OccupancyGrid g = test::free_grid(w, h, 0.1);
  g.origin_x_m = -1.0;
  g.origin_y_m = 2.0;
  for (Cell& c : g.cells) c = blocked(rng) ? (blocked(rng) ? Cell::kOccupied : Cell::kUnknown) : Cell::kFree;
  return g;
}

/// Brute force: centre distance to the nearest blocking cell or the ring outside the map, m.
double brute_force_distance(const OccupancyGrid& g, int ix, int iy, bool unknown_blocks) {
  double best = 1e30;
  for (int y = -1; y <= g.height; ++y) {
    for (int x = -1; x <= g.width; ++x) {
      const bool outside = !g.contains(x, y);
      if (outside || blocks(g.at(x, y), unknown_blocks)) best = std::min(best, std::hypot(x - ix, y - iy));
    }
  }
  return best * g.resolution_m;
}

TEST(Clearance, EdtEqualsBruteForce) {
  for (unsigned seed : {1u, 2u, 3u}) {
    const OccupancyGrid g = random_grid(23, 17, 0.08, seed);
    for (bool unknown_blocks : {true, false}) {
      const ClearanceField field(g, unknown_blocks);
      double max_seen = 0.0;
      for (int iy = 0; iy < g.height; ++iy) {
        for (int ix = 0; ix < g.width; ++ix) {
          const double expected = brute_force_distance(g, ix, iy, unknown_blocks);
          ASSERT_NEAR(field.cell_distance_m(ix, iy), expected, 1e-6) << ix << "," << iy;
          max_seen = std::max(max_seen, expected);
        }
      }
      EXPECT_NEAR(field.max_clearance_m(), max_seen, 1e-6);
    }
  }
}

/// Distance from a point to the map's edge (the outside of the map blocks).
double distance_to_edge_m(const OccupancyGrid& g, double x, double y) {
  const double w = g.width * g.resolution_m, h = g.height * g.resolution_m;
  return std::min({x - g.origin_x_m, g.origin_x_m + w - x, y - g.origin_y_m, g.origin_y_m + h - y});
}

/// Distance from a point to the square of cell (ix, iy).
double distance_to_cell_m(const OccupancyGrid& g, int ix, int iy, double x, double y) {
  const double x0 = g.origin_x_m + ix * g.resolution_m, y0 = g.origin_y_m + iy * g.resolution_m;
  const double dx = std::max({x0 - x, 0.0, x - x0 - g.resolution_m});
  const double dy = std::max({y0 - y, 0.0, y - y0 - g.resolution_m});
  return std::hypot(dx, dy);
}

/// True distance from a point to every blocking square of a grid (and to the outside of the map).
double brute_force_clearance(const OccupancyGrid& g, double x, double y) {
  double truth = distance_to_edge_m(g, x, y);
  for (int iy = 0; iy < g.height; ++iy) {
    for (int ix = 0; ix < g.width; ++ix) {
      if (blocks(g.at(ix, iy), true)) truth = std::min(truth, distance_to_cell_m(g, ix, iy, x, y));
    }
  }
  return truth;
}

TEST(Clearance, LowerBoundNeverExceedsTheTrueDistanceAndIsTight) {
  const OccupancyGrid g = random_grid(30, 30, 0.05, 7);
  const ClearanceField field(g);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> ux(g.origin_x_m, g.origin_x_m + 3.0), uy(g.origin_y_m, g.origin_y_m + 3.0);
  for (int trial = 0; trial < 2000; ++trial) {
    const double x = ux(rng), y = uy(rng);
    const double truth = brute_force_clearance(g, x, y);
    const double bound = field.clearance_lower_bound_m(x, y);
    ASSERT_LE(bound, truth + 1e-9);
    ASSERT_GE(field.clearance_upper_bound_m(x, y), truth - 1e-9);
    ASSERT_LE(field.clearance_upper_bound_m(x, y) - bound, 1.62 * g.resolution_m + 1e-9);
    ASSERT_GE(bound, truth - 2 * g.resolution_m - 1e-9);
  }
}

void expect_exact_clearance_equals_brute_force(double density, int min_exact_cases) {
  const OccupancyGrid g = random_grid(30, 30, density, 5);
  const ClearanceField field(g);
  std::mt19937 rng(13);
  std::uniform_real_distribution<double> ux(g.origin_x_m, g.origin_x_m + 3.0), uy(g.origin_y_m, g.origin_y_m + 3.0);
  int exact_cases = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    const double x = ux(rng), y = uy(rng), search = 0.35;
    const double truth = brute_force_clearance(g, x, y);
    const double exact = field.clearance_m(x, y, search);
    ASSERT_LE(exact, truth + 1e-9) << x << "," << y;
    if (truth < search) {
      ASSERT_NEAR(exact, truth, 1e-9) << x << "," << y;
      ++exact_cases;
    } else {
      ASSERT_GE(exact, field.clearance_lower_bound_m(x, y));
    }
  }
  EXPECT_GT(exact_cases, min_exact_cases);  // the comparison covered the near-contact band, not just open space
}

TEST(Clearance, ExactClearanceEqualsBruteForceWithinTheSearchDistance) {
  expect_exact_clearance_equals_brute_force(0.04, 500);
  // Sparse: most rows hold no blocking cell near the point, some none at all.
  expect_exact_clearance_equals_brute_force(0.003, 20);
}

TEST(Clearance, ExactClearanceEqualsBruteForceWhereARowsNearestObstacleIsFartherThanItsIndexHolds) {
  // 70 m square, 0.1 m cells, lone obstacles near its sides: about its centre, the nearest obstacle is
  // often 254 cells or more along its row, past what the row index holds, and nearer than the map's edge.
  OccupancyGrid g = test::free_grid(700, 700, 0.1);
  g.origin_x_m = -1.0;
  g.origin_y_m = 2.0;
  const std::vector<std::pair<int, int>> obstacles{{5, 5}, {690, 10}, {20, 680}, {650, 690}, {350, 20}, {8, 400}};
  for (const auto& [ix, iy] : obstacles) g.at(ix, iy) = Cell::kOccupied;
  const ClearanceField field(g);
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> ux(g.origin_x_m + 20.0, g.origin_x_m + 50.0),
      uy(g.origin_y_m + 20.0, g.origin_y_m + 50.0);
  int far_cases = 0;  // decided by an obstacle 254 or more columns away, nearer than the map's edge
  for (int trial = 0; trial < 300; ++trial) {
    const double x = ux(rng), y = uy(rng);
    const double truth = brute_force_clearance(g, x, y);
    ASSERT_NEAR(field.clearance_m(x, y, 100.0), truth, 1e-9) << x << "," << y;
    const CellIndex c = g.cell_of(x, y);
    for (const auto& [ix, iy] : obstacles) {
      const double d = distance_to_cell_m(g, ix, iy, x, y);
      if (std::abs(ix - c.ix) >= 254 && d < distance_to_edge_m(g, x, y) && std::abs(d - truth) < 1e-9) ++far_cases;
    }
  }
  EXPECT_GT(far_cases, 10);
}

TEST(Clearance, ALineKeepsItsClearanceExactlyWhenEverySampleAlongItDoes) {
  // The check passes over samples that a clearance met on the way vouches for; its answer must be
  // that of every half-cell sample, by brute force.
  const OccupancyGrid g = random_grid(40, 40, 0.01, 23);
  const ClearanceField field(g);
  std::mt19937 rng(29);
  std::uniform_real_distribution<double> ux(g.origin_x_m, g.origin_x_m + 4.0), uy(g.origin_y_m, g.origin_y_m + 4.0),
      needed(0.0, 0.6);
  int kept = 0, lost = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const std::array<double, 2> a{ux(rng), uy(rng)}, b{ux(rng), uy(rng)};
    const double clearance_m = needed(rng);
    const double length = std::hypot(b[0] - a[0], b[1] - a[1]);
    const int steps = std::max(1, static_cast<int>(std::ceil(length / (0.5 * g.resolution_m))));
    bool every = true;
    for (int i = 0; i <= steps && every; ++i) {
      const double t = double(i) / steps;
      every = brute_force_clearance(g, a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])) >= clearance_m - 1e-9;
    }
    ASSERT_EQ(line_keeps_clearance(field, a, b, clearance_m), every)
        << a[0] << "," << a[1] << " -> " << b[0] << "," << b[1] << " at " << clearance_m;
    ++(every ? kept : lost);
  }
  EXPECT_GT(kept, 30);  // both answers were tried
  EXPECT_GT(lost, 30);
}

TEST(Clearance, FootprintCheckIsExactAtTheRadius) {
  OccupancyGrid g = test::free_grid(40, 40, 0.05);  // 2 m x 2 m, wall on the column [1.0, 1.05)
  for (int iy = 0; iy < 40; ++iy) g.at(20, iy) = Cell::kOccupied;
  const ClearanceField field(g);
  EXPECT_TRUE(field.footprint_free(1.0 - 0.26, 1.0, 0.25));  // 0.26 m from the wall
  EXPECT_FALSE(field.footprint_free(1.0 - 0.24, 1.0, 0.25));
  EXPECT_TRUE(field.footprint_free(0.26, 1.0, 0.25));  // 0.26 m from the map's edge
  EXPECT_FALSE(field.footprint_free(0.24, 1.0, 0.25));
  EXPECT_TRUE(field.footprint_free(0.26, 0.26, 0.25));         // in a corner of the map
  EXPECT_TRUE(field.footprint_free(1.05 + 0.251, 1.0, 0.25));  // beyond the wall
}

TEST(Clearance, FootprintCheckAndOutsideTheMap) {
  OccupancyGrid g = test::free_grid(40, 40, 0.05);  // 2 m x 2 m, wall on the column at x = 1.0 m
  for (int iy = 0; iy < 40; ++iy) g.at(20, iy) = Cell::kOccupied;
  const ClearanceField field(g);
  EXPECT_TRUE(field.footprint_free(0.5, 1.0, 0.25));
  EXPECT_FALSE(field.footprint_free(0.85, 1.0, 0.25));  // 0.15 m from the wall
  EXPECT_FALSE(field.footprint_free(0.1, 1.0, 0.25));   // 0.1 m from the map's edge
  EXPECT_EQ(field.clearance_lower_bound_m(-1.0, 1.0), 0.0);
  EXPECT_EQ(field.clearance_lower_bound_m(1.02, 1.0), 0.0);  // inside the wall
}

TEST(Clearance, RowsOnSeveralThreadsGiveTheSameField) {
  const OccupancyGrid g = random_grid(300, 1100, 0.02, 9);  // enough rows for three bands
  const ClearanceField one(g);
  for (int threads : {2, 3, 64}) {
    const ClearanceField many(g, true, threads);
    ASSERT_EQ(many.max_clearance_m(), one.max_clearance_m());
    EXPECT_TRUE(std::equal(one.cell_distances_m(), one.cell_distances_m() + std::size_t(g.width) * g.height,
                           many.cell_distances_m()))
        << threads << " threads";
    for (double x = -0.95; x < 29.0; x += 1.37)
      ASSERT_EQ(many.clearance_m(x, 2.05 + x * 3.7, 1.0), one.clearance_m(x, 2.05 + x * 3.7, 1.0)) << threads;
  }
}

TEST(Clearance, ColumnsLongerThanTheirDistancesHoldStillGiveExactDistances) {
  // Three cells wide and 140,000 tall: the middle column's cells are up to 70,000 cells from the ring
  // above and below, more than a column distance holds; their nearest blocking cells are the ring's
  // at the sides (2 cells), the ring's ends, or the one occupied cell. Every cell is compared.
  OccupancyGrid g = test::free_grid(3, 140000, 0.1);
  const int blocked_row = 100000;
  const auto expected_cells = [&](int ix, int iy, bool blocked) {
    if (ix != 1) return 1;
    int d = std::min({2, iy + 1, g.height - iy});
    if (blocked) d = std::min(d, std::abs(iy - blocked_row));
    return d;
  };
  const auto expect_exact = [&](const ClearanceField& field, bool blocked) {
    int wrong = 0;
    for (int iy = 0; iy < g.height; ++iy)
      for (int ix = 0; ix < 3; ++ix)
        wrong += field.cell_distance_m(ix, iy) != float(expected_cells(ix, iy, blocked) * g.resolution_m);
    return wrong;
  };
  g.cells[std::size_t(blocked_row) * 3 + 1] = Cell::kOccupied;
  ClearanceField field(g);
  EXPECT_EQ(expect_exact(field, true), 0);
  // And after an update that frees the cell again.
  g.cells[std::size_t(blocked_row) * 3 + 1] = Cell::kFree;
  field.update(g, {{1, blocked_row}});
  EXPECT_EQ(expect_exact(field, false), 0);
}

TEST(Clearance, OneDimensionalTransformMatchesDefinition) {
  const std::int64_t big = std::int64_t{1} << 40;
  const std::int64_t f[7] = {big, 0, big, big, big, 0, big};
  std::int64_t d[7], z_num[7], z_den[7];
  int v[7];
  squared_distance_transform_1d(f, 7, d, v, z_num, z_den);
  const std::int64_t expected[7] = {1, 0, 1, 4, 1, 0, 1};
  for (int i = 0; i < 7; ++i) EXPECT_EQ(d[i], expected[i]);
}

TEST(Clearance, OneDimensionalTransformMatchesBruteForceOnRandomRows) {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 200; ++trial) {
    const int n = 1 + int(rng() % 300);
    const auto size = static_cast<std::size_t>(n);
    std::vector<std::int64_t> f(size), d(size), z_num(size), z_den(size);
    std::vector<int> v(size);
    for (std::int64_t& value : f) {
      const std::int64_t g = rng() % 4 == 0 ? 0 : std::int64_t(rng() % 400);
      value = g * g;  // squared column distances, as the field feeds it
    }
    squared_distance_transform_1d(f.data(), n, d.data(), v.data(), z_num.data(), z_den.data());
    for (int q = 0; q < n; ++q) {
      std::int64_t best = std::numeric_limits<std::int64_t>::max();
      for (int p = 0; p < n; ++p) best = std::min(best, std::int64_t(q - p) * (q - p) + f[std::size_t(p)]);
      ASSERT_EQ(d[std::size_t(q)], best) << "trial " << trial << " q " << q;
    }
  }
}

TEST(Clearance, OneDimensionalTransformIsExactAtTheBoundsOfItsPrecondition) {
  // n = 2^20 and f up to 2^40: the cross-multiplied breakpoints at their largest. A few values of f
  // small and far apart, the rest at the bound, so that the envelope spans the whole row.
  const int n = 1 << 20;
  const auto size = static_cast<std::size_t>(n);
  const std::int64_t big = std::int64_t{1} << 40;
  std::vector<std::int64_t> f(size, big), d(size), z_num(size), z_den(size);
  std::vector<int> v(size);
  std::mt19937 rng(5);
  for (int i = 0; i < 40; ++i) f[rng() % size] = std::int64_t(rng() % 1000000) * 1000;
  f[0] = big - 1;
  squared_distance_transform_1d(f.data(), n, d.data(), v.data(), z_num.data(), z_den.data());
  std::vector<int> probes = {0, 1, n / 2, n - 2, n - 1};
  for (int i = 0; i < 40; ++i) probes.push_back(static_cast<int>(rng() % size));
  for (const int q : probes) {
    std::int64_t best = std::numeric_limits<std::int64_t>::max();
    for (int p = 0; p < n; ++p) best = std::min(best, std::int64_t(q - p) * (q - p) + f[std::size_t(p)]);
    ASSERT_EQ(d[std::size_t(q)], best) << "q " << q;
  }
}

TEST(Clearance, AGridWithASideLongerThanTheTransformsRowsIsRefused) {
  EXPECT_TRUE(grid_size_problem(kMaxGridSide, 1.0).empty());
  EXPECT_NE(grid_size_problem(kMaxGridSide + 1, 1.0).find("a side may have at most"), std::string::npos);
  EXPECT_NE(grid_size_problem(2.0, kMaxGridSide + 1).find("a side may have at most"), std::string::npos);
  EXPECT_NE(grid_size_problem(2e4, 2e4).find("the limit is"), std::string::npos);
}

}  // namespace
}  // namespace flatnav
