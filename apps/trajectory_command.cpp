#include "trajectory_command.hpp"

#include <chrono>
#include <cmath>
#include <ostream>

#include "common.hpp"
#include "flatnav/primitives/io/input_error.hpp"
#include "flatnav/primitives/io/trajectory_csv.hpp"
#include "flatnav/primitives/io/trajectory_request.hpp"
#include "flatnav/primitives/time_scaling.hpp"
#include "json_line.hpp"
#include "svg_plot.hpp"

namespace flatnav::apps {
namespace {

constexpr double kRadToDeg = 180.0 / M_PI;

struct Solved {
  SolveStatus status;
  PlanarSegment segment;
  double stretch_factor;
  double max_lean_rad;
  double solve_time_us;
};

Solved solve_request(const FlatConstants& k, const TrajectoryRequest& request) {
  const Keyframe& from = request.keyframes.front();
  const Keyframe& to = request.keyframes.back();
  const PlanarProblem problem = planar_problem(from, to);
  const double duration_s = to.t_s - from.t_s;
  const auto start = std::chrono::steady_clock::now();
  Solved solved{};
  if (request.lean_limit_rad) {
    const StretchResult r = stretch_to_lean_limit(k, problem, duration_s, *request.lean_limit_rad);
    solved = {r.status, r.segment, r.stretch_factor, r.max_lean_rad, 0.0};
  } else {
    const PlanarSolution r = solve_planar(k, problem, duration_s);
    solved = {r.status, r.segment, 1.0, 0.0, 0.0};
  }
  solved.solve_time_us =
      std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start).count();
  if (solved.status == SolveStatus::kOk && !request.lean_limit_rad) {
    solved.max_lean_rad = max_combined_lean_rad(solved.segment, k.gravity_mps2);
  }
  return solved;
}

std::string trajectory_svg(const std::vector<TrajectorySample>& samples, double lean_limit_rad) {
  std::vector<double> t, x, y, vx, vy, lx, ly, lean, limit, speed;
  for (const TrajectorySample& s : samples) {
    t.push_back(s.t_s);
    x.push_back(s.x.x_m);
    y.push_back(s.y.x_m);
    vx.push_back(s.x.v_mps);
    vy.push_back(s.y.v_mps);
    speed.push_back(std::hypot(s.x.v_mps, s.y.v_mps));
    lx.push_back(s.x.lean_rad * kRadToDeg);
    ly.push_back(s.y.lean_rad * kRadToDeg);
    lean.push_back(std::hypot(s.x.lean_rad, s.y.lean_rad) * kRadToDeg);
    limit.push_back(lean_limit_rad * kRadToDeg);
  }
  const std::vector<Panel> panels = {
      {"Ball path seen from above", "x (m)", "y (m)", {{"ball contact point", "#1f77b4", x, y}}, true},
      {"Position", "t (s)", "m", {{"x", "#1f77b4", t, x}, {"y", "#ff7f0e", t, y}}},
      {"Velocity", "t (s)", "m/s", {{"vx", "#1f77b4", t, vx}, {"vy", "#ff7f0e", t, vy}, {"speed", "#2ca02c", t, speed}}},
      {"Lean", "t (s)", "degrees",
       {{"lean x", "#1f77b4", t, lx},
        {"lean y", "#ff7f0e", t, ly},
        {"combined", "#2ca02c", t, lean},
        {"limit", "#d62728", t, limit, true}}},
  };
  return render_panels("flatnav trajectory", panels);
}

}  // namespace

int run_trajectory(const TrajectoryOptions& options, std::ostream& out, std::ostream& err) {
  if (options.dt_s) require_positive("--dt", *options.dt_s);
  const RobotModel robot = load_robot(options.robot_path);
  const FlatConstants k = flat_constants(robot);
  const double dt_s = options.dt_s.value_or(1.0 / robot.control_rate_hz);
  const TrajectoryRequest request = read_trajectory_request(options.request_path);
  if (request.keyframes.size() != 2) {
    throw InputError(options.request_path, "this version plans between exactly two keyframes");
  }

  const Solved solved = solve_request(k, request);
  if (solved.status == SolveStatus::kLeanLimitUnreachable) {
    err << "flatnav trajectory: no solution: " << to_string(solved.status) << " (" << options.request_path << ")\n";
    return 1;
  }
  if (solved.status != SolveStatus::kOk) throw InputError(options.request_path, std::string(to_string(solved.status)));
  if (!request.lean_limit_rad && solved.max_lean_rad > robot.lean_limit_rad) {
    err << "flatnav trajectory: warning: the lean reaches " << solved.max_lean_rad * kRadToDeg
        << " degrees, above the robot's limit of " << robot.lean_limit_rad * kRadToDeg
        << "; add lean_limit_deg to the request to stretch the time\n";
  }

  const auto samples = sample_trajectory(k, solved.segment, request.keyframes.front().t_s, dt_s);
  const std::string svg =
      options.svg_path.empty() ? "" : trajectory_svg(samples, request.lean_limit_rad.value_or(robot.lean_limit_rad));
  write_trajectory_csv(options.out_path, samples);
  if (!options.svg_path.empty()) write_file_atomically(options.svg_path, svg);

  out << JsonLine()
             .add("duration_s", solved.segment.duration_s())
             .add("max_lean_deg", solved.max_lean_rad * kRadToDeg)
             .add("stretch_factor", solved.stretch_factor)
             .add("solve_time_us", solved.solve_time_us)
             .str()
      << "\n";
  return 0;
}

}  // namespace flatnav::apps
