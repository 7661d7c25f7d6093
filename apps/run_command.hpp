#pragma once
// `flatnav run`: plan on a map, execute in the simulation with re-planning,
// and report the trip (plan CSV, simulation log CSV, SVG report, JSON line).

#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include "flatnav/planner/planning_problem.hpp"
#include "flatnav/trips/trip.hpp"

namespace flatnav::apps {

struct RunOptions {
  std::string map_path;  ///< Empty: the bundled depot map, with the demo start, goal and push.
  std::string start;     ///< "X,Y"
  std::string goal;      ///< "X,Y"
  std::string robot_path;
  std::string primitives_path;
  std::string controller = "cascaded";
  std::vector<std::string> pushes;  ///< "T,VX,VY" each
  std::optional<unsigned> seed;     ///< Of the IMU noise: refused without imu_noise_deg > 0 (no effect); default 1.
  double imu_noise_deg = 0.0;
  double time_budget_ms = Termination{}.time_budget_ms;
  std::string out_dir = "out/run";
  std::string svg_path;  ///< Empty: <out_dir>/run.svg.
  std::string bag_path;  ///< Empty: no bag; else the trip as a ROS 1 bag (flatnav/io/trip_bag.hpp).
};

int run_run(const RunOptions& options, std::ostream& out, std::ostream& err);

}  // namespace flatnav::apps
