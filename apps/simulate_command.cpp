#include "simulate_command.hpp"

#include <chrono>
#include <cmath>
#include <ostream>
#include <sstream>

#include "common.hpp"
#include "flatnav/io/input_error.hpp"
#include "flatnav/io/json_line.hpp"
#include "flatnav/io/log_csv.hpp"
#include "flatnav/io/map_readers.hpp"
#include "flatnav/io/map_view.hpp"
#include "flatnav/io/output_files.hpp"
#include "flatnav/io/pictures.hpp"
#include "flatnav/io/robot_yaml.hpp"
#include "flatnav/io/svg_plot.hpp"
#include "flatnav/io/trajectory_csv.hpp"
#include "flatnav/maps/clearance.hpp"
#include "flatnav/primitives/stopping.hpp"
#include "flatnav/sim/simulator.hpp"
#include "flatnav/trips/trip.hpp"

namespace flatnav::apps {
namespace {

constexpr double kDegToRad = M_PI / 180.0;
constexpr int kMaxDelaySteps = 10000;  // 20 s at 500 Hz: a longer delay is no controller

}  // namespace

namespace {

std::vector<TrajectorySample> read_reference(const std::string& path) {
  std::vector<TrajectorySample> samples = read_trajectory_csv(path);
  for (std::size_t i = 1; i < samples.size(); ++i) {
    if (!(samples[i].t_s > samples[i - 1].t_s)) {
      throw InputError(path, "times must increase strictly (row " + std::to_string(i + 2) + ")");
    }
  }
  return samples;
}

}  // namespace

int run_simulate(const SimulateOptions& options, std::ostream& out, std::ostream& err) {
  std::vector<std::string> inputs = options.map_path.empty() ? std::vector<std::string>{} : map_files(options.map_path);
  inputs.insert(inputs.end(), {options.trajectory_path, options.robot_path});
  io::check_outputs({{"--out", options.out_path}, {"--svg", options.svg_path}}, inputs);
  const Robot robot = load_robot(options.robot_path);
  SimulationOptions sim;
  sim.controller = parse_controller(options.controller);
  sim.recover = options.recover;
  require_non_negative("--imu-noise-deg", options.imu_noise_deg);
  require_seed_has_noise(options.seed, options.imu_noise_deg);
  sim.seed = options.seed.value_or(sim.seed);
  if (options.control_delay_steps < 0) throw InputError("--control-delay-steps", "must not be negative");
  if (options.control_delay_steps > kMaxDelaySteps) {
    throw InputError("--control-delay-steps", "must be at most " + std::to_string(kMaxDelaySteps));
  }
  sim.imu_noise_rad = options.imu_noise_deg * kDegToRad;
  sim.control_delay_steps = options.control_delay_steps;
  if (!options.initial_lean_deg.empty()) {
    const auto [lx, ly] = parse_pair(options.initial_lean_deg, "--initial-lean-deg");
    sim.initial_lean_rad = std::array<double, 2>{lx * kDegToRad, ly * kDegToRad};
  }
  if (!options.initial_velocity.empty()) {
    const auto [vx, vy] = parse_pair(options.initial_velocity, "--initial-velocity");
    sim.initial_velocity_mps = std::array<double, 2>{vx, vy};
  }
  const std::vector<TrajectorySample> plan = read_reference(options.trajectory_path);
  const double end_s = plan.back().t_s + sim.settle_s;
  for (const std::string& push : options.pushes) {
    sim.pushes.push_back(parse_push(push));
    if (sim.pushes.back().t_s < plan.front().t_s || sim.pushes.back().t_s > end_s) {
      char span[96];
      std::snprintf(span, sizeof span, " s is outside the simulation (%.6g to %.6g s)", plan.front().t_s, end_s);
      throw InputError("--push", "at t = " + push.substr(0, push.find(',')) + span);
    }
  }
  require_sample_count("--trajectory", end_s - plan.front().t_s, robot.control_period_s());
  std::optional<OccupancyGrid> grid;
  if (!options.map_path.empty()) grid = load_map(options.map_path, robot.model(), {});

  const SimulationResult result = simulate(robot, Reference::from_samples(plan), sim);
  io::JsonLine json;
  json.add("fell", result.fell)
      .add("diverged", result.diverged)
      .add("max_lean_deg", result.max_lean_rad / kDegToRad)
      .add("max_tracking_error_m", result.max_tracking_error_m)
      .add("final_error_m", result.final_error_m)
      .add("max_torque_nm", result.max_torque_nm)
      .add("recoveries", static_cast<long>(result.recoveries));
  std::string svg;
  bool collided = false;
  if (grid) {
    const ClearanceField field(*grid, true, setup_threads());
    const double min_clearance = min_footprint_clearance_m(field, result.log, robot.footprint_radius_m());
    collided = min_clearance <= 0.0;
    json.add("collided", collided).add("min_clearance_m", min_clearance);
    if (!options.svg_path.empty()) {
      svg = io::simulation_map_svg("flatnav simulate on " + options.map_path, *grid, field, robot.footprint_radius_m(),
                                   plan, result);
    }
  } else if (!options.svg_path.empty()) {
    svg = io::simulation_svg(plan, result, robot.limits());
  }
  io::OutputSet files;
  files.add(options.out_path, [&](std::FILE* f) { write_simulation_log_csv(f, result.log); });
  if (!options.svg_path.empty()) files.add_text(options.svg_path, svg);
  files.commit();
  out << json.str() << "\n";
  if (result.fell || collided) {
    err << "flatnav simulate: the robot "
        << (result.diverged ? "went out of control (the state diverged)"
            : result.fell   ? "fell"
                            : "touched an obstacle")
        << " (log in " << options.out_path << ")\n";
    return 1;
  }
  return 0;
}

int run_recover(const RecoverOptions& options, std::ostream& out, std::ostream& err) {
  io::check_outputs({{"--out", options.out_path}, {"--svg", options.svg_path}}, {options.robot_path});
  const Robot robot = load_robot(options.robot_path);
  const FlatConstants& k = robot.flat();
  if (options.duration_s) require_positive("--duration", *options.duration_s);
  if (options.dt_s) require_positive("--dt", *options.dt_s);
  const auto [lx, ly] = parse_pair(options.lean_deg, "--lean-deg");
  const auto [vx, vy] = parse_pair(options.velocity, "--velocity");
  const auto [rx, ry] =
      options.lean_rate_deg.empty() ? std::pair{0.0, 0.0} : parse_pair(options.lean_rate_deg, "--lean-rate-deg");
  if (std::hypot(vx, vy) > 10.0 * robot.limits().normal.speed_limit_mps) {
    throw InputError("--velocity", "is more than ten times the robot's speed limit: no stop to plan");
  }
  const AxisState x{0.0, vx, lx * kDegToRad, rx * kDegToRad, 0.0}, y{0.0, vy, ly * kDegToRad, ry * kDegToRad, 0.0};
  const auto start = std::chrono::steady_clock::now();
  const StoppingTrajectory stop = stopping_trajectory(k, PlanarState{x, y}, robot.limits().normal.lean_limit_rad,
                                                      robot.limits().emergency_lean_rad, options.duration_s);
  const double solve_us = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start).count();
  if (stop.status == SolveStatus::kLeanLimitUnreachable ||
      (stop.status == SolveStatus::kIllConditioned && !options.duration_s)) {
    const bool leaning = std::hypot(x.lean_rad, y.lean_rad) > robot.limits().emergency_lean_rad;
    err << "flatnav recover: no solution: "
        << (leaning              ? "the lean is already past the emergency lean limit"
            : options.duration_s ? "no stop of the given --duration stays within the emergency lean limit"
                                 : "no stop from this speed stays within the emergency lean limit")
        << "\n";
    return 1;
  }
  if (stop.status == SolveStatus::kIllConditioned && options.duration_s) {
    throw InputError("--duration",
                     "is too short or too long to solve accurately: " + std::string(to_string(stop.status)));
  }
  if (stop.status != SolveStatus::kOk) throw InputError("flatnav recover", std::string(to_string(stop.status)));
  const Chain chain{{stop.segment}, 0.0};
  const double dt_s = options.dt_s.value_or(robot.control_period_s());
  require_sample_count(options.duration_s ? "--duration" : "--dt", chain.duration_s(), dt_s);
  const auto samples = sample_trajectory(k, chain, dt_s);
  io::OutputSet files;
  files.add(options.out_path, [&](std::FILE* f) { write_trajectory_csv(f, samples); });
  if (!options.svg_path.empty()) files.add_text(options.svg_path, io::stop_svg(samples));
  files.commit();
  const TrajectorySample& end = samples.back();
  out << io::JsonLine()
             .add("duration_s", chain.duration_s())
             .add("max_lean_deg", max_combined_lean_rad(chain, k.gravity_mps2) / kDegToRad)
             .add("stop_distance_m", std::hypot(end.x.x_m, end.y.x_m))
             .add("emergency", stop.emergency)
             .add("solve_time_us", solve_us)
             .str()
      << "\n";
  return 0;
}

}  // namespace flatnav::apps
