#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "flatnav/io/map_readers.hpp"
#include "flatnav/io/primitive_library_yaml.hpp"
#include "flatnav/maps/generated_map.hpp"
#include "flatnav/planner/lattice_planner.hpp"
#include "flatnav/primitives/trajectory_sampling.hpp"
#include "planner_test_support.hpp"

namespace flatnav {
namespace {

using test::expect_valid_plan;
using test::kCmu;
using test::kRobot;
using test::library;
using test::walled_room;

TEST(LatticePlanner, GoesAroundAWallAndMeetsEveryCondition) {
  const OccupancyGrid grid = walled_room();
  const ClearanceField field(grid);
  const std::array<double, 2> start{2.0, 2.0}, goal{10.0, 2.0};
  const PlanResult plan = plan_on_lattice(kCmu, PlanningMap(field, kRobot.footprint_radius_m), library(),
                                          planning_problem(at_rest(start), goal));
  expect_valid_plan(grid, plan, start, goal);
  double top = 0.0;
  for (const auto& s : sample_trajectory(kCmu, plan.chain, 0.05)) top = std::max(top, s.y.x_m);
  EXPECT_GT(top, 5.0 + kRobot.footprint_radius_m);  // it went over the wall's end
}

TEST(LatticePlanner, PlansOnTheRealDepotMap) {
  const std::string depot = test::data_map("depot.yaml");
  const OccupancyGrid grid = read_map_server(depot);
  const ClearanceField field(grid);
  const std::array<double, 2> start{2.53, 2.01}, goal{25.0, 7.3};
  const PlanResult plan = plan_on_lattice(kCmu, PlanningMap(field, kRobot.footprint_radius_m), library(),
                                          planning_problem(at_rest(start), goal));
  expect_valid_plan(grid, plan, start, goal);
}

// The depot demo's pair: the goal sits among posts, where states still moving look cheaper than the
// goal once found (the heuristic knows nothing of braking).
struct DepotDemo {
  OccupancyGrid grid = read_map_server(test::data_map("depot.yaml"));
  ClearanceField field{grid};
  std::array<double, 2> start{2.5, 2.0}, goal{25.0, 7.3};
  [[nodiscard]] PlanResult plan(const PlannerOptions& options) const {
    return plan_on_lattice(kCmu, PlanningMap(field, kRobot.footprint_radius_m), library(),
                           planning_problem(at_rest(start), goal), options);
  }
  /// The search runs on past the goal it found until it stalls.
  [[nodiscard]] static PlannerOptions without_slack_or_clearance_heuristic() {
    PlannerOptions options;
    options.goal_slack_s = 0.0;
    options.clearance_aware_heuristic = false;
    return options;
  }
};

TEST(LatticePlanner, AGoalFoundBeforeTheSearchStallsIsKeptNotTradedForTheGridPath) {
  const DepotDemo demo;
  const PlannerOptions options = DepotDemo::without_slack_or_clearance_heuristic();
  const PlanResult r = demo.plan(options);
  EXPECT_GT(r.expansions, options.stall_expansions);  // it did stall
  EXPECT_EQ(r.source, KeyframeSource::kLattice);
  expect_valid_plan(demo.grid, r, demo.start, demo.goal);
}

TEST(LatticePlanner, TheGoalSlackAndTheClearanceAwareHeuristicEndTheSearchSooner) {
  const DepotDemo demo;
  PlannerOptions without = DepotDemo::without_slack_or_clearance_heuristic();
  without.stall_expansions = 1'000'000;  // to its goal, however long it floods
  const PlanResult slow = demo.plan(without);
  const PlanResult fast = demo.plan(PlannerOptions{});
  expect_valid_plan(demo.grid, fast, demo.start, demo.goal);
  EXPECT_EQ(fast.source, KeyframeSource::kLattice);
  EXPECT_LT(fast.expansions, slow.expansions / 4);
}

TEST(LatticePlanner, ASearchThatFloodsGoesOnGreedierAndEndsSooner) {
  // Across a generated building, room to room through doors: at weight 2 the lattice floods the
  // rooms for over a thousand expansions; past flood_expansions it goes on at flood_weight.
  const OccupancyGrid grid = generated_building(1);
  const ClearanceField field(grid);
  const PlanningMap map(field, kRobot.footprint_radius_m + 0.05);
  const std::array<double, 2> start{9.425, 11.275}, goal{27.225, 2.775};
  PlannerOptions steady;
  steady.flood_weight = steady.heuristic_weight;
  steady.stall_expansions = 1'000'000;  // no grid path: the lattice's own search, however long
  PlannerOptions flooding = steady;
  flooding.flood_weight = PlannerOptions{}.flood_weight;
  PlanningProblem problem = planning_problem(at_rest(start), goal);
  problem.termination.time_budget_ms = test::kUnhurriedBudgetMs;  // the weights end the searches, not the clock
  LatticePlanner planner(kCmu, map, library(), steady);
  const PlanResult slow = planner.plan(problem, steady);
  const PlanResult fast = planner.plan(problem, flooding);
  ASSERT_TRUE(slow.ok());
  ASSERT_GT(slow.expansions, flooding.flood_expansions);
  EXPECT_EQ(fast.source, KeyframeSource::kLattice);
  expect_valid_plan(grid, fast, start, goal);
  EXPECT_LT(fast.expansions, slow.expansions / 2);
  EXPECT_EQ(fast.final_weight, flooding.flood_weight);
  EXPECT_EQ(slow.final_weight, steady.heuristic_weight);
}

TEST(LatticePlanner, ReportsGoalsInObstaclesAndUnreachableGoalsQuickly) {
  OccupancyGrid grid = walled_room();
  // Close the wall all the way up: the right half is sealed off.
  for (int iy = 0; iy < grid.height; ++iy)
    for (int ix = 118; ix < 122; ++ix) grid.at(ix, iy) = Cell::kOccupied;
  const ClearanceField field(grid);
  EXPECT_EQ(plan_on_lattice(kCmu, PlanningMap(field, kRobot.footprint_radius_m), library(),
                            planning_problem(at_rest({2, 2}), {6.0, 2.0}))
                .status,
            PlanStatus::kGoalInCollision);
  EXPECT_EQ(plan_on_lattice(kCmu, PlanningMap(field, kRobot.footprint_radius_m), library(),
                            planning_problem(at_rest({6.0, 2}), {2.0, 2.0}))
                .status,
            PlanStatus::kStartInCollision);
  const PlanResult sealed = plan_on_lattice(kCmu, PlanningMap(field, kRobot.footprint_radius_m), library(),
                                            planning_problem(at_rest({2, 2}), {10.0, 2.0}));
  EXPECT_EQ(sealed.status, PlanStatus::kGoalUnreachable);
  EXPECT_LT(sealed.planning_time_ms, 1000.0);
}

TEST(LatticePlanner, ABudgetStopsTheSearch) {
  const OccupancyGrid grid = walled_room();
  const ClearanceField field(grid);
  PlannerOptions options;
  options.grid_fallback = false;
  PlanningProblem problem = planning_problem(at_rest({2, 2}), {10.0, 2.0});
  problem.termination.max_expansions = 3;
  const PlanResult r =
      plan_on_lattice(kCmu, PlanningMap(field, kRobot.footprint_radius_m), library(), problem, options);
  EXPECT_EQ(r.status, PlanStatus::kBudgetExhausted);
}

TEST(LatticePlanner, WhenTheLatticeRunsOutTheGridPathBuildsTheSameCheckedChain) {
  const OccupancyGrid grid = walled_room();
  const ClearanceField field(grid);
  const std::array<double, 2> start{2.0, 2.0}, goal{10.0, 2.0};
  PlanningProblem problem = planning_problem(at_rest(start), goal);
  problem.termination.max_expansions = 3;
  const PlanResult r = plan_on_lattice(kCmu, PlanningMap(field, kRobot.footprint_radius_m), library(), problem);
  EXPECT_EQ(r.source, KeyframeSource::kGrid);
  expect_valid_plan(grid, r, start, goal);
}

TEST(LatticePlanner, AMovingStartIsConnectedByARegeneratedSegment) {
  const OccupancyGrid grid = walled_room();
  const ClearanceField field(grid);
  const AxisState sx{2.0, 0.4, 0.01, 0.0, 0.0}, sy{3.0, 0.0, 0.0, 0.0, 0.0};
  const PlanResult plan = plan_on_lattice(kCmu, PlanningMap(field, kRobot.footprint_radius_m), library(),
                                          planning_problem(PlanarState{sx, sy}, {4.0, 6.5}));
  ASSERT_EQ(plan.status, PlanStatus::kOk) << to_string(plan.status);
  const AxisState first = from_flat(kCmu, plan.chain.segments.front().x.jet(0.0));
  EXPECT_NEAR(first.v_mps, 0.4, 1e-9);
  EXPECT_NEAR(first.lean_rad, 0.01, 1e-12);
}

TEST(LatticePlanner, AGoalWhoseLatticeStateIsBlockedIsReachedFromANeighbour) {
  // A block right of the goal: the goal's footprint fits, that of its nearest lattice state does not.
  OccupancyGrid grid = walled_room();
  for (int iy = 30; iy < 60; ++iy)
    for (int ix = 205; ix < 215; ++ix) grid.at(ix, iy) = Cell::kOccupied;
  const ClearanceField field(grid);
  const double res = library().lattice.resolution_m, r = kRobot.footprint_radius_m;
  std::array<double, 2> goal{0.0, 2.0};
  // The planner's contact tolerance is 1 mm: a lattice state that close to the block is blocked for it.
  for (double x = 9.5; x < 10.3 && goal[0] == 0.0; x += 0.002) {
    if (field.footprint_free(x, 2.0, r) && !field.footprint_free(std::round(x / res) * res, 2.0, r + 1e-3)) goal[0] = x;
  }
  ASSERT_NE(goal[0], 0.0) << "no such goal position next to the block";
  const std::array<double, 2> start{8.0, 2.0};
  const PlanResult plan = plan_on_lattice(kCmu, PlanningMap(field, kRobot.footprint_radius_m), library(),
                                          planning_problem(at_rest(start), goal));
  expect_valid_plan(grid, plan, start, goal);
}

TEST(LatticePlanner, AnytimeModeImprovesOrKeepsTheFirstPlan) {
  const OccupancyGrid grid = walled_room();
  const ClearanceField field(grid);
  const PlanningMap map(field, kRobot.footprint_radius_m);
  const std::array<double, 2> start{2.0, 2.0}, goal{10.0, 2.0};
  PlannerOptions first;
  first.heuristic_weight = 3.0;
  PlannerOptions anytime = first;
  anytime.anytime = true;
  anytime.smooth = first.smooth = false;  // compare the searches' own plans
  PlanningProblem problem = planning_problem(at_rest(start), goal);
  const PlanResult a = plan_on_lattice(kCmu, map, library(), problem, first);
  problem.termination.time_budget_ms = 20000;
  const PlanResult b = plan_on_lattice(kCmu, map, library(), problem, anytime);
  expect_valid_plan(grid, b, start, goal);
  EXPECT_GT(b.solutions, 1);
  EXPECT_LT(b.final_weight, 3.0);
  // The searches minimize time plus a clearance penalty, so the duration itself may only mostly drop.
  EXPECT_LE(b.chain.duration_s(), a.chain.duration_s() * 1.05);
}

TEST(LatticePlanner, AGoalWithAVelocityIsReachedMovingAndUpright) {
  const OccupancyGrid grid = walled_room();
  const ClearanceField field(grid);
  const PlanningMap map(field, kRobot.footprint_radius_m);
  const PlanGoal goal{{10.0, 2.0}, {0.0, -0.5}};
  PlanningProblem problem;
  problem.start = at_rest({2, 2});
  problem.goal = goal;
  problem.termination.time_budget_ms = 30000;  // not a speed test
  const PlanResult plan = plan_on_lattice(kCmu, map, library(), problem);
  expect_valid_plan(grid, plan, {2.0, 2.0}, goal.position_m, goal.velocity_mps);
}

TEST(LatticePlanner, ABudgetTooSmallForAnythingEndsAtOnceWithThatReason) {
  const OccupancyGrid grid = walled_room();
  const ClearanceField field(grid);
  const PlanningMap map(field, kRobot.footprint_radius_m);
  LatticePlanner planner(kCmu, map, library());
  for (double budget_ms : {1e-9, 0.0, -1.0, std::nan("")}) {
    PlanningProblem problem = planning_problem(at_rest({2, 2}), {10.0, 2.0});
    problem.termination.time_budget_ms = budget_ms;
    const PlanResult r = planner.plan(problem);
    // A budget that is not a number >= 0 is the caller's mistake, not a budget.
    EXPECT_EQ(r.status, budget_ms >= 0.0 ? PlanStatus::kBudgetExhausted : PlanStatus::kInvalidProblem) << budget_ms;
    EXPECT_EQ(r.expansions, 0) << budget_ms;
    EXPECT_TRUE(r.chain.segments.empty()) << budget_ms;
  }
  // Bad endpoints are still named first: they are the caller's to fix, whatever the budget.
  PlanningProblem none = planning_problem(at_rest({6.0, 2.0}), {10.0, 2.0});
  none.termination.time_budget_ms = 1e-9;
  EXPECT_EQ(planner.plan(none).status, PlanStatus::kStartInCollision);
}

TEST(LatticePlanner, AnyPlanReturnedWithinATightBudgetIsCompleteAndChecked) {
  // Budgets from far too small to enough: each answer is a whole checked plan or budget exhausted.
  const OccupancyGrid grid = walled_room();
  const ClearanceField field(grid);
  const PlanningMap map(field, kRobot.footprint_radius_m);
  LatticePlanner planner(kCmu, map, library());
  const std::array<double, 2> start{2.0, 2.0}, goal{10.0, 2.0};
  int plans = 0;
  for (double budget_ms : {0.05, 0.2, 0.5, 1.0, 2.0, 5.0, 20.0, 200.0}) {
    PlanningProblem problem = planning_problem(at_rest(start), goal);
    problem.termination.time_budget_ms = budget_ms;
    const PlanResult r = planner.plan(problem);
    ASSERT_TRUE(r.status == PlanStatus::kOk || r.status == PlanStatus::kBudgetExhausted) << to_string(r.status);
    if (r.status != PlanStatus::kOk) continue;
    ++plans;
    expect_valid_plan(grid, r, start, goal);
  }
  EXPECT_GE(plans, 1);  // 200 ms is plenty here
}

TEST(LatticePlanner, AReusedPlannerAnswersAsAFreshOne) {
  // The same goal from other starts keeps the heuristic's distances; other goals restart it. Either
  // way each answer is the one a planner built for that query alone gives.
  const OccupancyGrid grid = walled_room();
  const ClearanceField field(grid);
  const PlanningMap map(field, kRobot.footprint_radius_m);
  LatticePlanner reused(kCmu, map, library());
  const std::array<std::array<double, 2>, 4> starts{{{2.0, 2.0}, {2.0, 6.5}, {9.0, 6.5}, {4.0, 1.0}}};
  for (const std::array<double, 2>& goal :
       {std::array<double, 2>{10.0, 2.0}, std::array<double, 2>{10.0, 2.0}, std::array<double, 2>{3.0, 7.0}}) {
    for (const std::array<double, 2>& start : starts) {
      if (std::hypot(start[0] - goal[0], start[1] - goal[1]) < 1.0) continue;
      const PlanResult a = reused.plan(planning_problem(at_rest(start), goal));
      const PlanResult b = plan_on_lattice(kCmu, map, library(), planning_problem(at_rest(start), goal));
      ASSERT_EQ(a.status, b.status);
      EXPECT_EQ(a.expansions, b.expansions);
      ASSERT_EQ(a.chain.segments.size(), b.chain.segments.size());
      EXPECT_NEAR(a.chain.duration_s(), b.chain.duration_s(), 1e-9);
    }
  }
}

TEST(LatticePlanner, PlannersOnTwoMapsSharingTheLibrarysTablesAnswerAsTheirOwnWould) {
  // The second map has a block on the route that the first lacks (an obstacle seen): each planner,
  // with the tables shared, answers as one that built its own does on its map.
  const OccupancyGrid open = walled_room();
  OccupancyGrid walled = open;
  for (int iy = 20; iy < 60; ++iy)
    for (int ix = 70; ix < 80; ++ix) walled.at(ix, iy) = Cell::kOccupied;
  const ClearanceField open_field(open), walled_field(walled);
  const PlanningMap open_map(open_field, kRobot.footprint_radius_m),
      walled_map(walled_field, kRobot.footprint_radius_m);
  const LibraryTablesPtr tables = build_library_tables(kCmu, library());
  LatticePlanner on_open(kCmu, open_map, library(), {}, tables), on_walled(kCmu, walled_map, library(), {}, tables);
  for (auto* planner : {&on_open, &on_walled}) {
    const PlanningMap& map = planner == &on_open ? open_map : walled_map;
    const PlanResult shared = planner->plan(planning_problem(at_rest({2.0, 2.0}), {10.0, 2.0}));
    const PlanResult own = plan_on_lattice(kCmu, map, library(), planning_problem(at_rest({2.0, 2.0}), {10.0, 2.0}));
    ASSERT_EQ(shared.status, own.status);
    EXPECT_EQ(shared.expansions, own.expansions);
    ASSERT_EQ(shared.chain.segments.size(), own.chain.segments.size());
    EXPECT_NEAR(shared.chain.duration_s(), own.chain.duration_s(), 1e-9);
    if (shared.status == PlanStatus::kOk)
      expect_valid_plan(planner == &on_open ? open : walled, shared, {2.0, 2.0}, {10.0, 2.0});
  }
}

TEST(LatticePlanner, AStartPastTheLimitsBrakesBackWithinThemThenPlans) {
  // Pushed to 1.4 m/s, past the 1 m/s limit and leaning: without braking there is no lattice start.
  const OccupancyGrid grid = walled_room();
  const ClearanceField field(grid);
  const PlanningMap map(field, kRobot.footprint_radius_m);
  const Limits limits = limits_of(kRobot);
  const PlanarState pushed{AxisState{2.0, 1.2, -0.04, 0.0, 0.0}, AxisState{5.5, 0.7, -0.02, 0.0, 0.0}};
  const std::array<double, 2> goal{10.0, 2.0};
  PlanningProblem problem = planning_problem(pushed, goal);
  EXPECT_NE(plan_on_lattice(kCmu, map, library(), problem).status, PlanStatus::kOk);  // no limits: no braking
  problem.limits = limits;
  const PlanResult r = plan_on_lattice(kCmu, map, library(), problem);
  ASSERT_EQ(r.status, PlanStatus::kOk) << to_string(r.status);
  EXPECT_GT(r.braking_s, 0.0);
  const auto samples = sample_trajectory(kCmu, r.chain, 0.005);
  // It starts at the pushed state itself (position, velocity and lean) and ends at rest at the goal.
  EXPECT_NEAR(samples.front().x.v_mps, 1.2, 1e-9);
  EXPECT_NEAR(samples.front().y.v_mps, 0.7, 1e-9);
  EXPECT_NEAR(samples.front().x.lean_rad, -0.04, 1e-9);
  EXPECT_NEAR(samples.back().x.x_m, goal[0], 1e-8);
  EXPECT_NEAR(samples.back().y.x_m, goal[1], 1e-8);
  EXPECT_NEAR(std::hypot(samples.back().x.v_mps, samples.back().y.v_mps), 0.0, 1e-8);
  // Never past the emergency lean; once back within the limits, it stays there; clear of the map.
  bool inside = false;
  for (const auto& sample : samples) {
    const double lean = std::hypot(sample.x.lean_rad, sample.y.lean_rad),
                 speed = std::hypot(sample.x.v_mps, sample.y.v_mps);
    ASSERT_LE(lean, limits.emergency_plan_lean_rad() * (1 + 1e-6)) << sample.t_s;
    inside = inside || (lean <= 0.9 * kRobot.lean_limit_rad && speed <= 0.9 * kRobot.speed_limit_mps);
    if (inside) {
      ASSERT_LE(lean, kRobot.lean_limit_rad * (1 + 1e-6)) << sample.t_s;
      ASSERT_LE(speed, kRobot.speed_limit_mps * (1 + 1e-5)) << sample.t_s;
    }
    ASSERT_TRUE(test::footprint_clear(grid, sample.x.x_m, sample.y.x_m, kRobot.footprint_radius_m)) << sample.t_s;
  }
  EXPECT_TRUE(inside);
  // Continuous through the cut: consecutive samples never jump.
  for (std::size_t i = 1; i < samples.size(); ++i) {
    ASSERT_LT(std::hypot(samples[i].x.v_mps - samples[i - 1].x.v_mps, samples[i].y.v_mps - samples[i - 1].y.v_mps),
              0.02)
        << i;
    ASSERT_LT(std::abs(samples[i].x.lean_rad - samples[i - 1].x.lean_rad), 0.005) << i;
  }
}

TEST(PlanningProblem, AnInvalidProblemIsNamedAndNotPlanned) {
  const OccupancyGrid grid = walled_room();
  const ClearanceField field(grid);
  const PlanningMap map(field, kRobot.footprint_radius_m);
  PlanningProblem problem = planning_problem(at_rest({2, 2}), {10.0, 2.0});
  EXPECT_TRUE(problem.validate().valid());
  problem.start.x.v_mps = std::nan("");
  EXPECT_FALSE(problem.validate().valid());
  EXPECT_NE(problem.validate().problem.find("start"), std::string::npos) << problem.validate().problem;
  EXPECT_EQ(plan_on_lattice(kCmu, map, library(), problem).status, PlanStatus::kInvalidProblem);
  problem = planning_problem(at_rest({2, 2}), {10.0, std::numeric_limits<double>::infinity()});
  EXPECT_EQ(plan_on_lattice(kCmu, map, library(), problem).status, PlanStatus::kInvalidProblem);
  problem = planning_problem(at_rest({2, 2}), {10.0, 2.0});
  problem.termination.max_expansions = -1;
  EXPECT_EQ(plan_on_lattice(kCmu, map, library(), problem).status, PlanStatus::kInvalidProblem);
  // Limits tighter than the library's lattice: the library cannot keep them.
  Limits tight = limits_of(kRobot);
  tight.normal.lean_limit_rad *= 0.8;
  problem.termination = {};
  problem.limits = tight;
  EXPECT_EQ(plan_on_lattice(kCmu, map, library(), problem).status, PlanStatus::kInvalidProblem);
  problem.limits = limits_of(kRobot);
  EXPECT_EQ(plan_on_lattice(kCmu, map, library(), problem).status, PlanStatus::kOk);
}

}  // namespace
}  // namespace flatnav
