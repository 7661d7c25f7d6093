#include "trajectory_command.hpp"

#include <chrono>
#include <cmath>
#include <ostream>

#include "common.hpp"
#include "flatnav/io/input_error.hpp"
#include "flatnav/io/json_line.hpp"
#include "flatnav/io/output_files.hpp"
#include "flatnav/io/pictures.hpp"
#include "flatnav/io/robot_yaml.hpp"
#include "flatnav/io/svg_plot.hpp"
#include "flatnav/io/trajectory_csv.hpp"
#include "flatnav/io/trajectory_request.hpp"
#include "flatnav/primitives/trajectory_request.hpp"

namespace flatnav::apps {
namespace {

constexpr double kRadToDeg = 180.0 / M_PI;

/// Why no duration meets the limits, when a keyframe says so itself: a fixed speed or lean above its limit.
std::string unreachable_reason(const TrajectoryRequest& request, const RobotModel& robot) {
  const double lean_limit = request.lean_limit_rad.value_or(robot.lean_limit_rad);
  for (std::size_t i = 0; i < request.keyframes.size(); ++i) {
    const auto& a = request.keyframes[i].axes;
    const double speed = std::hypot(a[0].v_mps.value_or(0.0), a[1].v_mps.value_or(0.0));
    const double lean = std::hypot(a[0].lean_rad.value_or(0.0), a[1].lean_rad.value_or(0.0));
    if (speed > robot.speed_limit_mps) {
      return "keyframes[" + std::to_string(i) + "] fixes a speed of " + io::format_number(speed) +
             " m/s, above the robot's speed limit of " + io::format_number(robot.speed_limit_mps) + " m/s";
    }
    if (lean > lean_limit) {
      return "keyframes[" + std::to_string(i) + "] fixes a lean of " + io::format_number(lean * kRadToDeg) +
             " degrees, above the lean limit of " + io::format_number(lean_limit * kRadToDeg);
    }
  }
  return std::string(to_string(SolveStatus::kLeanLimitUnreachable));
}

}  // namespace

int run_trajectory(const TrajectoryOptions& options, std::ostream& out, std::ostream& err) {
  io::check_outputs({{"--out", options.out_path}, {"--svg", options.svg_path}},
                    {options.request_path, options.robot_path});
  if (options.dt_s) require_positive("--dt", *options.dt_s);
  const auto setup = std::chrono::steady_clock::now();
  const Robot robot = load_robot(options.robot_path);  // its construction warms the solver: one-time work
  const double setup_us = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - setup).count();
  const FlatConstants& k = robot.flat();
  const double dt_s = options.dt_s.value_or(robot.control_period_s());
  const TrajectoryRequest request = read_trajectory_request(options.request_path);

  const RequestSolution solved = solve_request(k, robot.limits().normal, request);
  if (solved.status == SolveStatus::kLeanLimitUnreachable) {
    err << "flatnav trajectory: no solution: " << unreachable_reason(request, robot.model()) << " ("
        << options.request_path << ")\n";
    return 1;
  }
  if (solved.status != SolveStatus::kOk) throw InputError(options.request_path, std::string(to_string(solved.status)));
  require_sample_count("--dt", solved.chain.duration_s(), dt_s);
  const double max_lean_rad = max_combined_lean_rad(solved.chain, k.gravity_mps2);
  const double max_speed = max_speed_mps(solved.chain, k);
  if (!request.lean_limit_rad && !request.auto_time && max_lean_rad > robot.limits().normal.lean_limit_rad) {
    err << "flatnav trajectory: warning: the lean reaches " << max_lean_rad * kRadToDeg
        << " degrees, above the robot's limit of " << robot.limits().normal.lean_limit_rad * kRadToDeg
        << "; add lean_limit_deg to the request to stretch the time\n";
  }
  if (!request.auto_time && max_speed > robot.limits().normal.speed_limit_mps) {
    err << "flatnav trajectory: warning: the speed reaches " << max_speed << " m/s, above the robot's limit of "
        << robot.limits().normal.speed_limit_mps << " m/s\n";
  }

  const auto samples = sample_trajectory(k, solved.chain, dt_s);
  const std::string svg =
      options.svg_path.empty()
          ? ""
          : io::trajectory_svg(samples, request.keyframes,
                               request.lean_limit_rad.value_or(robot.limits().normal.lean_limit_rad));
  io::OutputSet files;
  files.add(options.out_path, [&](std::FILE* f) { write_trajectory_csv(f, samples); });
  if (!options.svg_path.empty()) files.add_text(options.svg_path, svg);
  files.commit();

  out << io::JsonLine()
             .add("duration_s", solved.chain.duration_s())
             .add("max_lean_deg", max_lean_rad * kRadToDeg)
             .add("stretch_factor", solved.stretch_factor)
             .add("solve_time_us", solved.solve_time_us)
             .add("setup_us", setup_us)
             .add("segments", static_cast<long>(solved.chain.segments.size()))
             .str()
      << "\n";
  return 0;
}

}  // namespace flatnav::apps
