#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include <ompl/base/goals/GoalState.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/SimpleSetup.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/tools/benchmark/Benchmark.h>
#include <ompl/util/Console.h>

#include "flatnav/planner/ompl_planner.hpp"
#include "planner_test_support.hpp"

namespace flatnav {
namespace {

namespace ob = ompl::base;
namespace og = ompl::geometric;
using test::expect_valid_plan;
using test::kCmu;
using test::kRobot;

/// The problem from rest at `start` to rest at `goal`, within the robot's limits, in `budget_ms`.
PlanningProblem ompl_problem(const std::array<double, 2>& start, const std::array<double, 2>& goal,
                             double budget_ms = 1000.0) {
  PlanningProblem problem = planning_problem(at_rest(start), goal);
  problem.limits = limits_of(kRobot);
  problem.termination.time_budget_ms = budget_ms;
  return problem;
}

class OmplPlanner : public ::testing::Test {
 protected:
  void SetUp() override { ompl::msg::setLogLevel(ompl::msg::LOG_WARN); }
  const OccupancyGrid grid_ = test::walled_room();
  const ClearanceField field_{grid_};
  const PlanningMap map_{field_, kRobot.footprint_radius_m};

  /// The room's query, (2, 2) to (10, 2), set on `setup` with the lattice planner behind OMPL's interface.
  std::shared_ptr<LatticeOmplPlanner> lattice_for_room_query(og::SimpleSetup& setup) const {
    ob::ScopedState<ob::RealVectorStateSpace> start(setup.getStateSpace()), goal(setup.getStateSpace());
    start[0] = 2.0, start[1] = 2.0, goal[0] = 10.0, goal[1] = 2.0;
    setup.setStartAndGoalStates(start, goal);
    auto lattice = std::make_shared<LatticeOmplPlanner>(setup.getSpaceInformation(), kCmu, map_, test::library());
    setup.setPlanner(lattice);
    return lattice;
  }
};

TEST_F(OmplPlanner, EveryKeyframeSourceGivesAValidTrajectoryAroundTheWall) {
  for (const std::string name : {"rrtconnect", "bitstar", "prmstar"}) {
    SCOPED_TRACE(name);
    OmplPlanOptions options;
    options.source = *parse_ompl_source(name);
    // BIT* and PRM* search for most of the budget; the chain's timing needs what is left, even on a slow machine.
    const PlanResult plan = plan_with_ompl(kCmu, map_, ompl_problem({2, 2}, {10.0, 2.0}, 1000.0), options);
    expect_valid_plan(grid_, plan, {2.0, 2.0}, {10.0, 2.0});
    ASSERT_GE(plan.keyframes_m.size(), 3u);  // it must turn round the wall's end
  }
  EXPECT_FALSE(parse_ompl_source("rrt-star").has_value());
}

TEST_F(OmplPlanner, TheMotionValidatorCatchesAThinWallBetweenTwoFreeStates) {
  const ob::SpaceInformationPtr si = make_plane_space(map_);
  ob::ScopedState<ob::RealVectorStateSpace> a(si->getStateSpace()), b(si->getStateSpace()), c(si->getStateSpace());
  a[0] = 4.0, a[1] = 2.0, b[0] = 8.0, b[1] = 2.0, c[0] = 4.0, c[1] = 7.0;
  EXPECT_TRUE(si->isValid(a.get()) && si->isValid(b.get()));
  EXPECT_FALSE(si->checkMotion(a.get(), b.get()));  // through the wall
  EXPECT_TRUE(si->checkMotion(a.get(), c.get()));   // along it
}

TEST_F(OmplPlanner, UnreachableAndBlockedGoalsAreReported) {
  EXPECT_EQ(plan_with_ompl(kCmu, map_, ompl_problem({2, 2}, {6.0, 2.0})).status, PlanStatus::kGoalInCollision);
  OccupancyGrid sealed = grid_;
  for (int iy = 0; iy < sealed.height; ++iy)
    for (int ix = 118; ix < 122; ++ix) sealed.at(ix, iy) = Cell::kOccupied;
  const ClearanceField field(sealed);
  const PlanningMap map(field, kRobot.footprint_radius_m);
  EXPECT_EQ(plan_with_ompl(kCmu, map, ompl_problem({2, 2}, {10.0, 2.0})).status, PlanStatus::kGoalUnreachable);
}

TEST_F(OmplPlanner, TheLatticePlannerRunsBehindOmplsInterfaceAndInItsBenchmark) {
  og::SimpleSetup setup(make_plane_space(map_));
  const auto lattice = lattice_for_room_query(setup);
  ASSERT_EQ(setup.solve(5.0), ob::PlannerStatus::EXACT_SOLUTION);
  const og::PathGeometric& path = setup.getSolutionPath();
  ASSERT_GT(path.getStateCount(), 10u);
  EXPECT_TRUE(path.check());  // every state and motion valid by the same checkers as OMPL's planners
  expect_valid_plan(grid_, lattice->last_result(), {2.0, 2.0}, {10.0, 2.0});

  ompl::tools::Benchmark benchmark(setup, "flatnav walled room");
  benchmark.addPlanner(lattice);
  benchmark.addPlanner(std::make_shared<og::RRTConnect>(setup.getSpaceInformation()));
  ompl::tools::Benchmark::Request request(5.0, 1024.0, 2, 0.5, false, false, false);
  benchmark.benchmark(request);
  const std::string log = (std::filesystem::temp_directory_path() / "flatnav_ompl_benchmark.log").string();
  ASSERT_TRUE(benchmark.saveResultsToFile(log.c_str()));
  std::stringstream text;
  text << std::ifstream(log).rdbuf();
  EXPECT_NE(text.str().find("FlatnavLattice"), std::string::npos);
  EXPECT_NE(text.str().find("RRTConnect"), std::string::npos);
  const auto& runs = benchmark.getRecordedExperimentData().planners;
  ASSERT_EQ(runs.size(), 2u);
  for (const auto& planner : runs) EXPECT_EQ(planner.runs.size(), 2u) << planner.name;
  std::filesystem::remove(log);
}

TEST_F(OmplPlanner, TheLatticePlannerHonoursTheProblemsValidityChecker) {
  // The problem's checker knows a keep-out band across the whole room, at 7.5 m < x < 8.5 m, which
  // the map does not: every way to the goal crosses it.
  const ob::SpaceInformationPtr si = make_plane_space(map_);
  si->setStateValidityChecker([this](const ob::State* s) {
    const double* v = s->as<ob::RealVectorStateSpace::StateType>()->values;
    return map_.field().footprint_free(v[0], v[1], kRobot.footprint_radius_m) && !(v[0] > 7.5 && v[0] < 8.5);
  });
  si->setup();
  og::SimpleSetup setup(si);
  const auto lattice = lattice_for_room_query(setup);
  EXPECT_NE(setup.solve(5.0), ob::PlannerStatus::EXACT_SOLUTION);
  EXPECT_FALSE(setup.haveExactSolutionPath());
  EXPECT_EQ(lattice->last_result().status, PlanStatus::kRejectedByChecker);
}

}  // namespace
}  // namespace flatnav
