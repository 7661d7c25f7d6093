#include "trajectory_command.hpp"

#include <chrono>
#include <cmath>
#include <ostream>

#include "common.hpp"
#include "flatnav/primitives/io/input_error.hpp"
#include "flatnav/primitives/io/output_files.hpp"
#include "flatnav/primitives/io/yaml_helpers.hpp"
#include "flatnav/primitives/io/trajectory_csv.hpp"
#include "flatnav/primitives/io/trajectory_request.hpp"
#include "flatnav/primitives/auto_timing.hpp"
#include "flatnav/primitives/time_scaling.hpp"
#include "json_line.hpp"
#include "svg_plot.hpp"

namespace flatnav::apps {
namespace {

constexpr double kRadToDeg = 180.0 / M_PI;

struct Solved {
  SolveStatus status = SolveStatus::kInvalidInput;
  Chain chain;
  double stretch_factor = 1.0;
  double solve_time_us = 0.0;
};

using Clock = std::chrono::steady_clock;

double elapsed_us(Clock::time_point start) {
  return std::chrono::duration<double, std::micro>(Clock::now() - start).count();
}

/// More keyframes with times: one chain, stretched as a whole to the request's lean
/// limit and the robot's speed limit when a lean limit is given.
Solved solve_timed_chain(const FlatConstants& k, const RobotModel& robot, const TrajectoryRequest& request) {
  std::vector<double> durations;
  for (std::size_t i = 1; i < request.keyframes.size(); ++i) {
    durations.push_back(request.keyframes[i].t_s - request.keyframes[i - 1].t_s);
  }
  const auto start = Clock::now();
  Solved solved;
  if (request.lean_limit_rad) {
    ChainStretch r = stretch_chain(k, request.keyframes, durations, {*request.lean_limit_rad, robot.speed_limit_mps});
    solved.status = r.status;
    solved.chain = std::move(r.solution.chain);
    solved.stretch_factor = r.stretch_factor;
  } else {
    ChainSolution r = solve_chain(k, request.keyframes, durations);
    solved.status = r.status;
    solved.chain = std::move(r.chain);
  }
  solved.solve_time_us = elapsed_us(start);
  return solved;
}

/// Two keyframes with times: the single-segment QP (exact rest-to-rest stretch);
/// when the speed limit binds instead of the lean, the chain stretch handles both.
Solved solve_two_keyframes(const FlatConstants& k, const RobotModel& robot, const TrajectoryRequest& request) {
  const Keyframe& from = request.keyframes.front();
  const Keyframe& to = request.keyframes.back();
  const PlanarProblem problem = planar_problem(from, to);
  const double duration_s = to.t_s - from.t_s;
  const auto start = Clock::now();
  Solved solved;
  if (request.lean_limit_rad) {
    const StretchResult r = stretch_to_lean_limit(k, problem, duration_s, *request.lean_limit_rad);
    solved.status = r.status;
    solved.chain = {{r.segment}, from.t_s};
    solved.stretch_factor = r.stretch_factor;
    if (r.status == SolveStatus::kOk && max_speed_mps(r.segment, k) > robot.speed_limit_mps) {
      return solve_timed_chain(k, robot, request);
    }
  } else {
    const PlanarSolution r = solve_planar(k, problem, duration_s);
    solved.status = r.status;
    solved.chain = {{r.segment}, from.t_s};
  }
  solved.solve_time_us = elapsed_us(start);
  return solved;
}

/// auto_time: the durations are chosen within the lean limit (the request's, else the robot's) and the speed limit.
Solved solve_auto_timed(const FlatConstants& k, const RobotModel& robot, const TrajectoryRequest& request) {
  AutoTimingOptions options = auto_timing_within({request.lean_limit_rad.value_or(robot.lean_limit_rad), robot.speed_limit_mps});
  options.smoothness_weight = request.smoothness_weight.value_or(options.smoothness_weight);
  const auto start = Clock::now();
  AutoTimingResult r = auto_time_chain(k, request.keyframes, options);
  Solved solved;
  solved.status = r.status;
  solved.solve_time_us = elapsed_us(start);
  if (r.status == SolveStatus::kOk) {
    solved.chain = std::move(r.solution.chain);
    solved.stretch_factor = r.stretch_factor;
  }
  return solved;
}

std::string trajectory_svg(const std::vector<TrajectorySample>& samples, const std::vector<Keyframe>& keyframes,
                           double lean_limit_rad) {
  std::vector<double> t, x, y, vx, vy, lx, ly, lean, limit, speed, key_x, key_y;
  for (const Keyframe& kf : keyframes) {
    if (kf.axes[0].x_m && kf.axes[1].x_m) key_x.push_back(*kf.axes[0].x_m), key_y.push_back(*kf.axes[1].x_m);
  }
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
      {"Ball path seen from above", "x (m)", "y (m)",
       {{"ball contact point", "#1f77b4", x, y}, {"keyframes", "#d62728", key_x, key_y, false, true}}, true},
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
  io::check_outputs({{"--out", options.out_path}, {"--svg", options.svg_path}}, {options.request_path, options.robot_path});
  if (options.dt_s) require_positive("--dt", *options.dt_s);
  const RobotModel robot = load_robot(options.robot_path);
  const FlatConstants k = flat_constants(robot);
  const double dt_s = options.dt_s.value_or(1.0 / robot.control_rate_hz);
  const TrajectoryRequest request = read_trajectory_request(options.request_path);

  const Solved solved = request.auto_time                ? solve_auto_timed(k, robot, request)
                        : request.keyframes.size() == 2 ? solve_two_keyframes(k, robot, request)
                                                         : solve_timed_chain(k, robot, request);
  if (solved.status == SolveStatus::kLeanLimitUnreachable) {
    err << "flatnav trajectory: no solution: " << unreachable_reason(request, robot) << " (" << options.request_path << ")\n";
    return 1;
  }
  if (solved.status != SolveStatus::kOk) throw InputError(options.request_path, std::string(to_string(solved.status)));
  require_sample_count("--dt", solved.chain.duration_s(), dt_s);
  const double max_lean_rad = max_combined_lean_rad(solved.chain, k.gravity_mps2);
  const double max_speed = max_speed_mps(solved.chain, k);
  if (!request.lean_limit_rad && !request.auto_time && max_lean_rad > robot.lean_limit_rad) {
    err << "flatnav trajectory: warning: the lean reaches " << max_lean_rad * kRadToDeg
        << " degrees, above the robot's limit of " << robot.lean_limit_rad * kRadToDeg
        << "; add lean_limit_deg to the request to stretch the time\n";
  }
  if (!request.auto_time && max_speed > robot.speed_limit_mps) {
    err << "flatnav trajectory: warning: the speed reaches " << max_speed << " m/s, above the robot's limit of "
        << robot.speed_limit_mps << " m/s\n";
  }

  const auto samples = sample_trajectory(k, solved.chain, dt_s);
  const std::string svg =
      options.svg_path.empty()
          ? ""
          : trajectory_svg(samples, request.keyframes, request.lean_limit_rad.value_or(robot.lean_limit_rad));
  io::OutputSet files;
  files.add(options.out_path, [&](std::FILE* f) { write_trajectory_csv(f, samples); });
  if (!options.svg_path.empty()) files.add_text(options.svg_path, svg);
  files.commit();

  out << JsonLine()
             .add("duration_s", solved.chain.duration_s())
             .add("max_lean_deg", max_lean_rad * kRadToDeg)
             .add("stretch_factor", solved.stretch_factor)
             .add("solve_time_us", solved.solve_time_us)
             .add("segments", static_cast<long>(solved.chain.segments.size()))
             .str()
      << "\n";
  return 0;
}

}  // namespace flatnav::apps
