#include "flatnav/sim/simulator.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <random>

#include "flatnav/sim/recovery.hpp"

namespace flatnav {
namespace {

/// The reference being tracked: the plan, or a stopping trajectory since `start_s`.
struct ActiveReference {
  const Reference* plan;
  std::optional<Reference> stop;

  [[nodiscard]] std::array<AxisState, 2> at(double t_s) const { return stop ? stop->at(t_s) : plan->at(t_s); }
  [[nodiscard]] double end_s() const { return stop ? stop->end_time_s() : plan->end_time_s(); }
};

bool disturbed(const std::array<AxisState, 2>& ref, const Measured& m, const SimulationOptions& o) {
  const double position = std::hypot(ref[0].x_m - m.x.x_m, ref[1].x_m - m.y.x_m);
  const double velocity = std::hypot(ref[0].v_mps - m.x.v_mps, ref[1].v_mps - m.y.v_mps);
  const double lean = std::hypot(ref[0].lean_rad - m.x.lean_rad, ref[1].lean_rad - m.y.lean_rad);
  return position > o.recovery_position_error_m || velocity > o.recovery_velocity_error_mps ||
         lean > o.recovery_lean_error_rad;
}

/// Builds the initial plant state from the reference's first instant and the overrides.
PlantState initial_state(const FlatConstants& k, const Reference& reference, const SimulationOptions& o) {
  std::array<AxisState, 2> start = reference.at(reference.start_time_s());
  for (int axis = 0; axis < 2; ++axis) {
    if (o.initial_lean_rad) start[axis].lean_rad = (*o.initial_lean_rad)[axis], start[axis].lean_rate_radps = 0.0;
    if (o.initial_velocity_mps) start[axis].v_mps = (*o.initial_velocity_mps)[axis];
  }
  return {plant_from_state(k, start[0]), plant_from_state(k, start[1])};
}

}  // namespace

SimulationResult simulate(const RobotModel& robot, const Reference& reference, const SimulationOptions& options) {
  const Plant plant(robot, options.plant);
  const FlatConstants& k = plant.constants;
  Controller controller(options.controller, robot);
  const double control_dt = 1.0 / robot.control_rate_hz;
  const double physics_dt = control_dt / std::max(1, options.physics_substeps);
  std::mt19937 rng(options.seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::deque<std::array<double, 2>> delayed(static_cast<std::size_t>(std::max(0, options.control_delay_steps)),
                                            std::array<double, 2>{0.0, 0.0});

  PlantState state = initial_state(k, reference, options);
  ActiveReference active{&reference, std::nullopt};
  SimulationResult result;
  std::vector<Push> pushes = options.pushes;
  std::sort(pushes.begin(), pushes.end(), [](const Push& a, const Push& b) { return a.t_s < b.t_s; });
  std::size_t next_push = 0;
  double last_trigger_s = -1e9;
  // The outer loop may command a little past the normal limit to correct errors; recovery may use the emergency one.
  constexpr double kCommandMargin_rad = 0.0175;  // 1 degree
  double lean_limit = robot.lean_limit_rad + kCommandMargin_rad;

  const double t0 = reference.start_time_s();
  for (long step = 0;; ++step) {
    const double t = t0 + step * control_dt;
    if (t > std::max(reference.end_time_s(), active.end_s()) + options.settle_s + 1e-9) break;
    while (next_push < pushes.size() && pushes[next_push].t_s < t + control_dt / 2) {
      // Ball and body together: the ball's absolute rotation speeds up, the lean rate is unchanged.
      state[0].theta_rate_radps += pushes[next_push].vx_mps / k.radius_m;
      state[1].theta_rate_radps += pushes[next_push].vy_mps / k.radius_m;
      ++next_push;
    }
    Measured measured{observed_state(k, state[0]), observed_state(k, state[1])};
    if (options.imu_noise_rad > 0.0) {
      for (AxisState* m : {&measured.x, &measured.y}) {
        m->lean_rad += options.imu_noise_rad * noise(rng);
        m->lean_rate_radps += options.imu_noise_rad / control_dt * 0.1 * noise(rng);
      }
    }
    std::array<AxisState, 2> ref = active.at(t);
    if (options.recover && t - last_trigger_s > 0.2 && disturbed(ref, measured, options)) {
      // Stop from the measured state.
      AxisState now[2] = {measured.x, measured.y};
      // Lean acceleration is not measured: the stop starts from zero and lets the balancer absorb the rest.
      const auto begin = std::chrono::steady_clock::now();
      const StoppingTrajectory stop =
          stopping_trajectory(k, now[0], now[1], robot.lean_limit_rad, robot.emergency_lean_limit_rad);
      result.recovery_solve_us.push_back(
          std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - begin).count());
      if (stop.status == SolveStatus::kOk) {
        active.stop = Reference::from_chain(Chain{{stop.segment}, t}, k);
        lean_limit = robot.emergency_lean_limit_rad;
        ++result.recoveries;
        ref = active.at(t);
      }
      last_trigger_s = t;
    }
    std::array<double, 2> torque = controller.update(measured, ref, lean_limit, control_dt);
    for (double& tau : torque) tau = std::clamp(tau, -robot.max_torque_nm, robot.max_torque_nm);
    if (!delayed.empty()) {
      delayed.push_back(torque);
      torque = delayed.front();
      delayed.pop_front();
    }

    const AxisState x = observed_state(k, state[0]), y = observed_state(k, state[1]);
    result.log.push_back({t, x, y, ref[0].x_m, ref[1].x_m, torque[0], torque[1], active.stop.has_value()});
    const double lean = std::hypot(x.lean_rad, y.lean_rad);
    result.max_lean_rad = std::max(result.max_lean_rad, lean);
    result.max_tracking_error_m = std::max(result.max_tracking_error_m, std::hypot(x.x_m - ref[0].x_m, y.x_m - ref[1].x_m));
    result.max_torque_nm = std::max({result.max_torque_nm, std::abs(torque[0]), std::abs(torque[1])});
    if (lean > options.fall_lean_rad) {
      result.fell = true;
      break;
    }
    for (int sub = 0; sub < std::max(1, options.physics_substeps); ++sub) plant.step(state, torque, physics_dt);
  }
  const std::array<AxisState, 2> goal = active.at(1e300);
  const LogRow& last = result.log.back();
  result.final_error_m = std::hypot(last.x.x_m - goal[0].x_m, last.y.x_m - goal[1].x_m);
  return result;
}

}  // namespace flatnav
