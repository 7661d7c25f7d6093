// The closed-loop suite (ctest label closed-loop): seeded random trips on the bundled map, the real
// maps in tests/data/maps and generated rooms, some pushed. Each trip is planned, executed in the
// simulation with re-planning, and checked from the simulation log against the occupancy grid,
// independently of the planner: it reaches the goal, never falls, and the footprint touches nothing.
#include <gtest/gtest.h>

#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include "../planner/planner_test_support.hpp"
#include "flatnav/io/map_readers.hpp"
#include "flatnav/maps/generated_map.hpp"
#include "flatnav/trips/random_trips.hpp"

namespace flatnav {
namespace {

/// OMPL's sampler (the loop's fallback keyframe source) is seeded once for the whole binary, so a
/// trip that falls back to it is reproducible.
class SeededOmpl : public ::testing::Environment {
 public:
  void SetUp() override {
    ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
    ompl::RNG::setSeed(12345);
  }
};
const ::testing::Environment* const kSeededOmpl = ::testing::AddGlobalTestEnvironment(new SeededOmpl);

constexpr int kTripsPerMap = 15;  // CI's bounded sample; `flatnav campaign` runs the big one

/// Every logged state against the grid, by brute force over the cells under the footprint.
void expect_safe_arrival(const NavigationWorld& world, const TripSpec& spec, const TripResult& trip) {
  ASSERT_EQ(trip.plan_status, PlanStatus::kOk) << to_string(trip.plan_status);
  EXPECT_FALSE(trip.fell());
  EXPECT_TRUE(trip.reached()) << "final error " << trip.final_error_m << " m after " << trip.duration_s << " s";
  EXPECT_LT(trip.final_error_m, 0.1);
  const double radius = world.robot().footprint_radius_m();
  for (const LogRow& row : trip.simulation.log) {
    ASSERT_TRUE(test::footprint_clear(world.grid(), row.x.x_m, row.y.x_m, radius))
        << "contact at t " << row.t_s << " s, (" << row.x.x_m << ", " << row.y.x_m << ")";
    ASSERT_LT(std::hypot(row.x.lean_rad, row.y.lean_rad), 0.349) << "t " << row.t_s;
  }
  const LogRow& first = trip.simulation.log.front();
  EXPECT_NEAR(first.x.x_m, spec.start_m[0], 1e-9);
  EXPECT_NEAR(first.y.x_m, spec.start_m[1], 1e-9);
}

void run_campaign(const NavigationWorld& world, unsigned seed) {
  int pushed = 0;
  for (const TripSpec& spec : random_trips(world, kTripsPerMap, seed)) {
    SCOPED_TRACE(testing::Message() << "trip " << spec.start_m[0] << "," << spec.start_m[1] << " -> " << spec.goal_m[0]
                                    << "," << spec.goal_m[1] << " with " << spec.pushes.size() << " pushes");
    TripOptions options;
    options.pushes = spec.pushes;
    options.seed = seed;
    pushed += !spec.pushes.empty();
    expect_safe_arrival(world, spec, run_trip(world, spec.start_m, spec.goal_m, options));
  }
  EXPECT_GT(pushed, 0);
}

PrimitiveLibrary default_library() { return test::library(); }

/// The bundled depot's world, built once for the tests that drive on it.
const NavigationWorld& depot() {
  static const NavigationWorld world(test::kRobot, read_map_server(FLATNAV_SOURCE_DIR "/config/maps/depot.yaml"),
                                     default_library());
  return world;
}

constexpr ControllerKind kFeedbackControllers[] = {ControllerKind::kCascaded, ControllerKind::kLqr,
                                                   ControllerKind::kInverseDynamics};

TEST(ClosedLoopTrips, OnTheBundledDepotMap) {
  const NavigationWorld& world = depot();
  run_campaign(world, 11);
}

TEST(ClosedLoopTrips, OnGeneratedRooms) {
  for (unsigned seed : {3u, 4u}) {
    const NavigationWorld world(test::kRobot, generated_room(seed), default_library());
    run_campaign(world, seed);
  }
}

TEST(ClosedLoopTrips, OnTheRealWarehouseMap) {
  const std::string path = test::data_map("warehouse.yaml");
  const NavigationWorld world(test::kRobot, read_map_server(path), default_library());
  run_campaign(world, 12);
}

TEST(ClosedLoopTrips, OnTheRealHundredMetreMap) {
  const std::string path = test::data_map("100by100_20.yaml");
  const NavigationWorld world(test::kRobot, read_map_server(path), default_library());
  run_campaign(world, 13);
}

TEST(ClosedLoop, APushIsAnsweredWithinAControlStepAndTheTripStillArrives) {
  const NavigationWorld& world = depot();
  TripOptions options;
  options.pushes = {{8.0, 0.3, -0.2}};
  const TripSpec spec{{2.5, 2.0}, {25.0, 7.3}, options.pushes};
  const TripResult trip = run_trip(world, spec.start_m, spec.goal_m, options);
  expect_safe_arrival(world, spec, trip);
  ASSERT_FALSE(trip.replans.empty());
  EXPECT_NEAR(trip.replans.front().t_s, 8.0, 0.5);  // noticed soon after the push
  EXPECT_TRUE(trip.replans.front().ok());
}

TEST(ClosedLoop, WithoutPushesTheFirstPlanIsFollowedWithoutReplanning) {
  const NavigationWorld& world = depot();
  const TripSpec spec{{2.5, 2.0}, {25.0, 7.3}, {}};
  // Every feedback controller: a push is noticed by 0.2 m/s of velocity error at once, and tracking a plan must not
  // look like one.
  for (ControllerKind kind : kFeedbackControllers) {
    TripOptions options;
    options.controller = kind;
    const TripResult trip = run_trip(world, spec.start_m, spec.goal_m, options);
    expect_safe_arrival(world, spec, trip);
    EXPECT_TRUE(trip.replans.empty()) << static_cast<int>(kind);
    EXPECT_NEAR(trip.duration_s, trip.first_plan.duration_s(), 1.0);
  }
}

TEST(ClosedLoop, WithANoisyImuEveryControllerStillArrives) {
  // 0.2 degrees of lean noise (0.17 rad/s on the lean rate) jitters the ball by tenths of a m/s: the
  // velocity threshold rises above that jitter (with the fixed 0.2 m/s, a stop every 0.3 s and the
  // cascaded and LQR balancers fell; with 0.4 m/s after 1 cm, the LQR never arrived). Now 2, 8 and
  // 13 re-plans (1, 7 and 11 of them stops).
  const NavigationWorld& world = depot();
  const TripSpec spec{{2.5, 2.0}, {25.0, 7.3}, {}};
  for (ControllerKind kind : kFeedbackControllers) {
    TripOptions options;
    options.controller = kind;
    options.imu_noise_rad = 0.2 * M_PI / 180.0;
    const TripResult trip = run_trip(world, spec.start_m, spec.goal_m, options);
    expect_safe_arrival(world, spec, trip);
    EXPECT_LT(trip.duration_s, 2.0 * trip.first_plan.duration_s()) << static_cast<int>(kind);
    EXPECT_LT(trip.replans.size(), 40u) << static_cast<int>(kind);
  }
}

TEST(ClosedLoop, AGoalInAnObstacleIsNotDriven) {
  const NavigationWorld world(test::kRobot, generated_room(3), default_library());
  const TripResult trip = run_trip(world, {1.0, 1.0}, {0.05, 0.05}, {});
  EXPECT_EQ(trip.plan_status, PlanStatus::kGoalInCollision);
  EXPECT_TRUE(trip.simulation.log.empty());
}

}  // namespace
}  // namespace flatnav

namespace flatnav {
namespace {

TEST(ClosedLoopPlans, AGridPathPlanThroughTheAislesHasASaneDuration) {
  // Warehouse: the lattice gives up at the loop's cap and the grid path's keyframes are timed instead.
  // Once the timing's uniform stretch multiplied that chain's time by a million (it cannot lower a
  // speed the keyframes pin), and the robot stood for the rest of the trip.
  const NavigationWorld world(test::kRobot, read_map_server(FLATNAV_SOURCE_DIR "/tests/data/maps/warehouse.yaml"),
                              default_library());
  const std::array<double, 2> start{-4.0721145716075569, -21.063203354572629},
      goal{-13.256367654222919, 10.169315739114055};
  PlanningProblem problem = planning_problem(at_rest(start), goal);
  problem.termination = navigator_termination();  // the loop's cap
  problem.termination.time_budget_ms = test::kUnhurriedBudgetMs;
  const PlanResult plan = plan_on_lattice(world.constants(), world.planning_map(), world.library(), problem,
                                          closed_loop_planner_options(test::kRobot));
  ASSERT_EQ(plan.source, KeyframeSource::kGrid);
  ASSERT_TRUE(plan.ok());
  double longest = 0.0, length_m = 0.0;
  for (const auto& s : plan.chain.segments) longest = std::max(longest, s.duration_s());
  for (std::size_t i = 1; i < plan.keyframes_m.size(); ++i) {
    length_m += std::hypot(plan.keyframes_m[i][0] - plan.keyframes_m[i - 1][0],
                           plan.keyframes_m[i][1] - plan.keyframes_m[i - 1][1]);
  }
  // No slower on average than the slowest speed an interval may be held to (0.3 m/s) allows.
  EXPECT_LT(plan.chain.duration_s(), length_m / 0.3)
      << to_string(plan.source) << ", " << plan.chain.segments.size() << " segments, longest " << longest << " s, "
      << length_m << " m, " << plan.chain.duration_s() << " s, smoothed " << plan.smoothed;
}

}  // namespace
}  // namespace flatnav
