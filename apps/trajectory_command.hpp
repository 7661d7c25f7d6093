#pragma once
// `flatnav trajectory`: solve a keyframe request into a trajectory CSV.

#include <iosfwd>
#include <optional>
#include <string>

namespace flatnav::apps {

struct TrajectoryOptions {
  std::string request_path;
  std::string out_path;        ///< Trajectory CSV.
  std::string robot_path;      ///< Empty: the built-in CMU ballbot.
  std::string svg_path;        ///< Empty: no plot.
  std::optional<double> dt_s;  ///< Empty: one control period of the robot.
};

/// Runs the command; prints the JSON result line on `out` and problems on `err`.
/// Returns the exit code: 0 ok, 1 no solution. Throws InputError on bad input (exit 2).
int run_trajectory(const TrajectoryOptions& options, std::ostream& out, std::ostream& err);

}  // namespace flatnav::apps
