// How closely the executed motion follows the plan, without pushes: seeded random trips per map
// (the campaign's generator), each planned with the closed loop's planner options and simulated
// with the cascaded controller. Prints, per map, the largest executed lean, the largest executed
// minus planned lean, and the max / median tracking error. Not a Google Benchmark.
//   build/bench/tracking_on_plans [TRIPS_PER_MAP] [TORQUE_FEEDFORWARD]     (default 30, the robot's 1)
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "bench_stats.hpp"
#include "flatnav/io/map_readers.hpp"
#include "flatnav/io/primitive_library_yaml.hpp"
#include "flatnav/primitives/planar_extrema.hpp"
#include "flatnav/trips/random_trips.hpp"

int main(int argc, char** argv) {
  using namespace flatnav;
  const int trips = argc > 1 ? std::atoi(argv[1]) : 30;
  RobotModel model;
  if (argc > 2) model.torque_feedforward = std::atof(argv[2]);
  const Robot robot(model);
  const FlatConstants& k = robot.flat();
  const PrimitiveLibrary library = generate_library(k, default_lattice(model));
  constexpr double kDeg = 180.0 / M_PI;
  for (const std::string& path : {std::string(FLATNAV_SOURCE_DIR "/tests/data/maps/100by100_15.yaml"),
                                  std::string(FLATNAV_SOURCE_DIR "/tests/data/maps/warehouse.yaml"),
                                  std::string(FLATNAV_SOURCE_DIR "/config/maps/depot.yaml")}) {
    const NavigationWorld world(robot, read_map_server(path), library);
    double worst_lean = 0.0, worst_excess = 0.0;
    std::vector<double> tracking;
    for (const TripSpec& spec : random_trips(world, trips, 5)) {
      PlanningProblem problem = planning_problem(at_rest(spec.start_m), spec.goal_m);
      problem.termination = navigator_termination();  // the loop's cap
      const PlanResult plan =
          plan_on_lattice(k, world.planning_map(), library, problem, closed_loop_planner_options(robot));
      if (plan.status != PlanStatus::kOk) continue;
      SimulationOptions options;
      options.record_log = false;
      const SimulationResult run = simulate(robot, Reference::from_chain(plan.chain, k), options);
      worst_lean = std::max(worst_lean, run.max_lean_rad);
      worst_excess = std::max(worst_excess, run.max_lean_rad - max_combined_lean_rad(plan.chain, k.gravity_mps2));
      tracking.push_back(run.max_tracking_error_m);
    }
    std::printf(
        "%-18s plans %3zu  max lean %.2f deg  executed - planned %.2f deg  tracking max %.1f cm, median %.1f cm\n",
        std::filesystem::path(path).filename().c_str(), tracking.size(), worst_lean * kDeg, worst_excess * kDeg,
        100.0 * bench::percentile(tracking, 1.0), 100.0 * bench::percentile(tracking, 0.5));
  }
  return 0;
}
