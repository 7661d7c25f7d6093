// The margin a plan keeps off obstacles where the map has room for it (plan_keeping_margin): kept
// through a door with room to spare, given up (and the tightest point reported) through a door only
// the footprint itself fits, and kept on seeded pairs of a real map wherever a path for the grown
// footprint exists. Clearances are checked against the grid, independently of the planner.
#include <gtest/gtest.h>

#include <optional>
#include <random>
#include <utility>

#include "flatnav/io/map_readers.hpp"
#include "flatnav/maps/distance_field.hpp"
#include "flatnav/planner/margin.hpp"
#include "planner_test_support.hpp"

namespace flatnav {
namespace {

using test::expect_valid_plan;
using test::footprint_clear;
using test::kCmu;
using test::kRobot;
using test::library;

constexpr double kMargin_m = 0.05;
constexpr double kCheckTolerance_m = 2e-3;  // the continuous check's contact tolerance, and a little

/// Plans on lattice planners built for each map as asked; counts the plain map's builds.
struct MarginQuery {
  explicit MarginQuery(const OccupancyGrid& grid, double margin_m = kMargin_m)
      : field(grid), grown(field, kRobot.footprint_radius_m + margin_m), margin_m(margin_m) {}

  MarginPlan plan(const std::array<double, 2>& start, const std::array<double, 2>& goal) {
    const auto plain = [&]() -> const PlanningMap& {
      ++plain_builds;
      if (!plain_map) plain_map.emplace(field, kRobot.footprint_radius_m);
      return *plain_map;
    };
    const auto plan_on = [&](const PlanningMap& map, const PlanningProblem& problem) {
      return plan_on_lattice(kCmu, map, library(), problem);
    };
    return plan_keeping_margin(kCmu, planning_problem(at_rest(start), goal), margin_m, grown, plain, plan_on);
  }

  ClearanceField field;
  PlanningMap grown;
  std::optional<PlanningMap> plain_map;
  double margin_m;
  int plain_builds = 0;
};

/// Every sample's footprint, grown by `margin_m` less the check's tolerance, is clear of the grid.
void expect_margin_kept(const OccupancyGrid& grid, const PlanResult& plan, double margin_m) {
  for (const auto& s : sample_trajectory(kCmu, plan.chain, 0.01)) {
    ASSERT_TRUE(footprint_clear(grid, s.x.x_m, s.y.x_m, kRobot.footprint_radius_m + margin_m - kCheckTolerance_m))
        << "t " << s.t_s;
  }
}

/// The tightest point is where the chain is at the reported time, and its gap is the grid's there.
void expect_exact_tightest_point(const OccupancyGrid& grid, const MarginPlan& answer) {
  const auto& p = answer.margin.tightest_point_m;
  const PlanarState at = answer.plan.chain.state(kCmu, answer.margin.tightest_time_s);
  EXPECT_NEAR(at.x.x_m, p[0], 1e-9);
  EXPECT_NEAR(at.y.x_m, p[1], 1e-9);
  const double gap_m = answer.margin.tightest_gap_m;
  EXPECT_TRUE(footprint_clear(grid, p[0], p[1], kRobot.footprint_radius_m + gap_m - 1e-6));
  EXPECT_FALSE(footprint_clear(grid, p[0], p[1], kRobot.footprint_radius_m + gap_m + 1e-6));
  // No instant is tighter (sampled independently, every 5 ms).
  for (const auto& s : sample_trajectory(kCmu, answer.plan.chain, 0.005)) {
    ASSERT_TRUE(footprint_clear(grid, s.x.x_m, s.y.x_m, kRobot.footprint_radius_m + gap_m - 1e-4)) << s.t_s;
  }
}

/// Labels of the 4-connected components of the cells that are 1 (0 elsewhere): the harness's own flood fill.
std::vector<int> components(const OccupancyGrid& grid, const std::vector<std::uint8_t>& cells) {
  std::vector<int> label(cells.size(), 0);
  std::vector<std::size_t> stack;
  int next = 0;
  for (std::size_t seed = 0; seed < cells.size(); ++seed) {
    if (!cells[seed] || label[seed]) continue;
    label[seed] = ++next, stack.assign(1, seed);
    while (!stack.empty()) {
      const std::size_t i = stack.back();
      stack.pop_back();
      const int ix = int(i % grid.width), iy = int(i / grid.width);
      for (const auto& [dx, dy] : {std::pair{1, 0}, {-1, 0}, {0, 1}, {0, -1}}) {
        if (!grid.contains(ix + dx, iy + dy)) continue;
        const std::size_t j = std::size_t(iy + dy) * grid.width + (ix + dx);
        if (cells[j] && !label[j]) label[j] = next, stack.push_back(j);
      }
    }
  }
  return label;
}

/// A 10 m x 6 m room split by a wall at x = 5 m with one door of the given width centred at y = 3 m.
OccupancyGrid room_with_door(double door_m) {
  OccupancyGrid g = test::free_grid(200, 120, 0.05);
  for (int iy = 0; iy < 120; ++iy) {
    if (std::abs((iy + 0.5) * 0.05 - 3.0) < 0.5 * door_m) continue;
    for (int ix = 98; ix < 102; ++ix) g.at(ix, iy) = Cell::kOccupied;
  }
  return g;
}

TEST(Margin, IsKeptThroughADoorWithRoomForIt) {
  const OccupancyGrid grid = room_with_door(0.8);  // 15 cm to spare on each side of the footprint
  MarginQuery query(grid);
  const std::array<double, 2> start{2.0, 1.0}, goal{8.0, 5.0};
  const MarginPlan answer = query.plan(start, goal);
  expect_valid_plan(grid, answer.plan, start, goal);
  EXPECT_TRUE(answer.margin.kept);
  EXPECT_EQ(query.plain_builds, 0);  // the footprint's own map was not needed
  EXPECT_GE(answer.margin.tightest_gap_m, kMargin_m - kCheckTolerance_m);
  EXPECT_DOUBLE_EQ(answer.plan.min_clearance_m, answer.margin.tightest_gap_m);
  expect_margin_kept(grid, answer.plan, kMargin_m);
}

TEST(Margin, IsGivenUpOnlyWhereNoPathHasRoomAndTheTightestPointIsReported) {
  // 0.56 m: the 0.5 m footprint passes with 3 cm to spare a side, the footprint grown by 5 cm cannot.
  const OccupancyGrid grid = room_with_door(0.56);
  MarginQuery query(grid);
  const std::array<double, 2> start{2.0, 1.0}, goal{8.0, 5.0};
  const MarginPlan answer = query.plan(start, goal);
  expect_valid_plan(grid, answer.plan, start, goal);
  EXPECT_FALSE(answer.margin.kept);
  EXPECT_EQ(query.plain_builds, 1);
  EXPECT_DOUBLE_EQ(answer.margin.margin_m, kMargin_m);
  EXPECT_LT(answer.margin.tightest_gap_m, kMargin_m);
  // The tightest point is in the door, where the chain is at the reported time, and its gap is the grid's.
  const auto& p = answer.margin.tightest_point_m;
  EXPECT_NEAR(p[0], 5.0, 0.5);
  EXPECT_NEAR(p[1], 3.0, 0.3);
  expect_exact_tightest_point(grid, answer);
}

TEST(Margin, AStartNearerAWallThanTheMarginIsPlannedFromAndSaysSo) {
  OccupancyGrid grid = test::free_grid(160, 120, 0.05);
  for (int iy = 0; iy < 120; ++iy) grid.at(0, iy) = Cell::kOccupied;  // a wall along x = 0..0.05
  MarginQuery query(grid);
  const std::array<double, 2> start{0.05 + kRobot.footprint_radius_m + 0.02, 3.0}, goal{6.0, 3.0};
  const MarginPlan answer = query.plan(start, goal);
  expect_valid_plan(grid, answer.plan, start, goal);
  EXPECT_FALSE(answer.margin.kept);
  // Starting away from the wall, the ball first swings back toward it: the tightest point is there.
  EXPECT_LT(answer.margin.tightest_gap_m, 0.02);
  EXPECT_NEAR(answer.margin.tightest_point_m[0], start[0], 0.02);
  expect_exact_tightest_point(grid, answer);
}

TEST(Margin, NoMarginPlansOnTheFootprintAlone) {
  const OccupancyGrid grid = room_with_door(0.8);
  MarginQuery query(grid, 0.0);
  const MarginPlan answer = query.plan({2.0, 1.0}, {8.0, 5.0});
  ASSERT_TRUE(answer.plan.ok());
  EXPECT_FALSE(answer.margin.kept);
  EXPECT_EQ(answer.margin.margin_m, 0.0);
  EXPECT_EQ(query.plain_builds, 1);
}

TEST(Margin, IsKeptOnSeededPairsWhereverTheGrownFootprintHasAPath) {
  const OccupancyGrid grid = read_map_server(test::data_map("depot.yaml"));
  MarginQuery query(grid);
  const double grown_m = kRobot.footprint_radius_m + kMargin_m;
  const std::vector<std::uint8_t> plain = passable_for_footprint(grid, query.field, kRobot.footprint_radius_m);
  const std::vector<std::uint8_t> roomy = passable_for_footprint(grid, query.field, grown_m);
  std::mt19937 rng(11);
  std::uniform_int_distribution<int> ux(0, grid.width - 1), uy(0, grid.height - 1);
  auto draw = [&](const std::vector<std::uint8_t>& cells) {
    for (;;) {
      const int ix = ux(rng), iy = uy(rng);
      if (cells[std::size_t(iy) * grid.width + ix])
        return std::array<double, 2>{grid.center_x_m(ix), grid.center_y_m(iy)};
    }
  };
  const std::vector<int> label = components(grid, roomy);
  const auto label_at = [&](const std::array<double, 2>& p) {
    const CellIndex c = grid.cell_of(p[0], p[1]);
    return label[std::size_t(c.iy) * grid.width + c.ix];
  };
  for (int pair = 0; pair < 8; ++pair) {
    std::array<double, 2> start = draw(roomy), goal = draw(roomy);
    while (label_at(start) != label_at(goal)) goal = draw(roomy);  // a path with room exists
    const MarginPlan answer = query.plan(start, goal);
    ASSERT_TRUE(answer.plan.ok()) << pair;
    EXPECT_TRUE(answer.margin.kept) << pair;
    expect_margin_kept(grid, answer.plan, kMargin_m);
  }
  // And a start only the footprint fits at (within the margin of a wall) still has a plan.
  std::array<double, 2> tight{};
  for (;;) {
    tight = draw(plain);
    const CellIndex c = grid.cell_of(tight[0], tight[1]);
    if (!roomy[std::size_t(c.iy) * grid.width + c.ix]) break;
  }
  const MarginPlan answer = query.plan(tight, draw(roomy));
  ASSERT_TRUE(answer.plan.ok());
  EXPECT_FALSE(answer.margin.kept);
  EXPECT_LT(answer.margin.tightest_gap_m, kMargin_m);
}

TEST(MarginReport, TheTightestGapIsTheLeastOfTheExactGapsEvery10msAndNoInstantIsTighter) {
  const OccupancyGrid grid = read_map_server(test::data_map("depot.yaml"));
  MarginQuery query(grid);
  const double radius_m = kRobot.footprint_radius_m;
  const std::vector<std::uint8_t> roomy = passable_for_footprint(grid, query.field, radius_m + kMargin_m);
  std::mt19937 rng(5);
  std::uniform_int_distribution<int> ux(0, grid.width - 1), uy(0, grid.height - 1);
  const auto draw = [&]() {
    for (;;) {
      const int ix = ux(rng), iy = uy(rng);
      if (roomy[std::size_t(iy) * grid.width + ix])
        return std::array<double, 2>{grid.center_x_m(ix), grid.center_y_m(iy)};
    }
  };
  const auto exact_gap = [&](const Chain& chain, double t_s) {
    const PlanarState s = chain.state(kCmu, t_s);
    return query.field.clearance_m(s.x.x_m, s.y.x_m, 1e3) - radius_m;
  };
  int plans = 0;
  for (int pair = 0; pair < 12; ++pair) {
    const MarginPlan answer = query.plan(draw(), draw());
    if (!answer.plan.ok()) continue;
    ++plans;
    const Chain& chain = answer.plan.chain;
    const MarginReport report = margin_report(kCmu, query.field, radius_m, chain, kMargin_m, answer.margin.kept);
    // Every 10 ms, as the report scans (the same instants), each gap exact.
    const double t0 = chain.start_time_s, t1 = chain.end_time_s();
    const int steps = std::max(1, static_cast<int>(std::ceil((t1 - t0) / 0.01)));
    double scanned_m = exact_gap(chain, t0);
    for (int i = 1; i <= steps; ++i) scanned_m = std::min(scanned_m, exact_gap(chain, t0 + (t1 - t0) * i / steps));
    EXPECT_LE(report.tightest_gap_m, scanned_m + 1e-12) << pair;
    EXPECT_NEAR(report.tightest_gap_m, exact_gap(chain, t0 + report.tightest_time_s), 1e-12) << pair;
    // Sampled every 1 ms, no instant is tighter than the report by more than the footprint can travel
    // in the 5 ms to the nearest 10 ms instant (at most 6 mm at the chains' speeds), and none is
    // looser than the report by more than it travels in 1 ms.
    double fine_m = scanned_m;
    for (double t = t0; t <= t1; t += 1e-3) fine_m = std::min(fine_m, exact_gap(chain, t));
    EXPECT_LE(report.tightest_gap_m, fine_m + 6e-3) << pair;
    EXPECT_GE(report.tightest_gap_m, fine_m - 1.5e-3) << pair;
  }
  EXPECT_GE(plans, 8);
}

}  // namespace
}  // namespace flatnav
