#include "flatnav/sim/simulator.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <limits>
#include <random>

#include "flatnav/primitives/limits.hpp"
#include "flatnav/primitives/stopping.hpp"

namespace flatnav {
namespace {

/// The reference being tracked: the plan, or a stopping trajectory since `start_s`.
struct ActiveReference {
  const Reference* plan;
  std::optional<Reference> stop;

  [[nodiscard]] PlanarState at(double t_s) const { return stop ? stop->at(t_s) : plan->at(t_s); }
  [[nodiscard]] double end_s() const { return stop ? stop->end_time_s() : plan->end_time_s(); }
};

/// The reference's first instant with the overrides.
PlanarState initial_state(const Reference& reference, const SimulationOptions& o) {
  PlanarState start = reference.at(reference.start_time_s());
  for (int axis = 0; axis < 2; ++axis) {
    if (o.initial_lean_rad) start[axis].lean_rad = (*o.initial_lean_rad)[axis], start[axis].lean_rate_radps = 0.0;
    if (o.initial_velocity_mps) start[axis].v_mps = (*o.initial_velocity_mps)[axis];
  }
  return start;
}

}  // namespace

Simulation::Simulation(const Robot& robot, const PlanarState& initial, double t0_s, const SimulationOptions& options)
    : plant_(robot, options.plant),
      options_(options),
      controller_(options.controller, robot),
      control_dt_s_(robot.control_period_s()),
      t_s_(t0_s),
      rng_(options.seed),
      delayed_(static_cast<std::size_t>(std::max(0, options.control_delay_steps)), std::array<double, 2>{0.0, 0.0}),
      state_{plant_from_state(plant_.constants, initial[0]), plant_from_state(plant_.constants, initial[1])},
      pushes_(options.pushes) {
  std::sort(pushes_.begin(), pushes_.end(), [](const Push& a, const Push& b) { return a.t_s < b.t_s; });
  apply_pushes_and_measure();
}

PlanarState Simulation::true_state() const {
  return {observed_state(plant_.constants, state_[0]), observed_state(plant_.constants, state_[1])};
}

void Simulation::apply_pushes_and_measure() {
  const FlatConstants& k = plant_.constants;
  while (next_push_ < pushes_.size() && pushes_[next_push_].t_s < t_s_ + control_dt_s_ / 2) {
    apply_push(pushes_[next_push_].vx_mps, pushes_[next_push_].vy_mps);
    ++next_push_;
  }
  measured_ = {observed_state(k, state_[0]), observed_state(k, state_[1])};
  if (options_.imu_noise_rad > 0.0) {
    for (AxisState* m : {&measured_.x, &measured_.y}) {
      m->lean_rad += options_.imu_noise_rad * noise_(rng_);
      m->lean_rate_radps += options_.imu_noise_rad / control_dt_s_ * 0.1 * noise_(rng_);
    }
  }
}

void Simulation::apply_push(double vx_mps, double vy_mps) {
  // Ball and body together: the ball's absolute rotation speeds up, the lean rate is unchanged.
  state_[0].theta_rate_radps += vx_mps / plant_.constants.radius_m;
  state_[1].theta_rate_radps += vy_mps / plant_.constants.radius_m;
}

void Simulation::push_now(double vx_mps, double vy_mps) {
  if (!std::isfinite(vx_mps) || !std::isfinite(vy_mps)) return;
  apply_push(vx_mps, vy_mps);
  // Only the speed moves at once (the IMU noise on the lean is kept as drawn).
  measured_.x.v_mps = observed_state(plant_.constants, state_[0]).v_mps;
  measured_.y.v_mps = observed_state(plant_.constants, state_[1]).v_mps;
}

void Simulation::step(const PlanarState& ref, double lean_command_limit_rad, bool recovering) {
  if (result_.fell) return;
  const ControlOutput control = controller_.update(measured_, ref, lean_command_limit_rad, control_dt_s_);
  std::array<double, 2> torque = control.torque_nm;
  if (!delayed_.empty()) {
    delayed_.push_back(torque);
    torque = delayed_.front();
    delayed_.pop_front();
  }
  const auto [x, y] = true_state();
  // A state that is no longer finite is a robot out of control: fallen, and said so.
  const bool finite = std::isfinite(x.x_m) && std::isfinite(y.x_m) && std::isfinite(x.v_mps) &&
                      std::isfinite(y.v_mps) && std::isfinite(x.lean_rad) && std::isfinite(y.lean_rad) &&
                      std::isfinite(x.lean_rate_radps) && std::isfinite(y.lean_rate_radps) &&
                      std::isfinite(torque[0]) && std::isfinite(torque[1]);
  if (!finite) {
    mark_diverged();
    return;
  }
  const LogRow row{t_s_,
                   x,
                   y,
                   ref.x.x_m,
                   ref.y.x_m,
                   torque[0],
                   torque[1],
                   recovering,
                   ref.x.lean_rad,
                   ref.y.lean_rad,
                   control.lean_saturated};
  if (options_.record_log || result_.log.empty()) {
    result_.log.push_back(row);
  } else {
    result_.log.back() = row;  // the latest only
  }
  record_saturation(control);
  // sqrt, not hypot, in the per-step bookkeeping: the values are far from overflow.
  const double lean = std::sqrt(x.lean_rad * x.lean_rad + y.lean_rad * y.lean_rad);
  const double planned_lean = std::sqrt(ref.x.lean_rad * ref.x.lean_rad + ref.y.lean_rad * ref.y.lean_rad);
  result_.max_lean_rad = std::max(result_.max_lean_rad, lean);
  result_.max_lean_over_plan_rad = std::max(result_.max_lean_over_plan_rad, lean - planned_lean);
  const double ex = x.x_m - ref.x.x_m, ey = y.x_m - ref.y.x_m;
  result_.max_tracking_error_m = std::max(result_.max_tracking_error_m, std::sqrt(ex * ex + ey * ey));
  result_.max_torque_nm = std::max({result_.max_torque_nm, std::abs(torque[0]), std::abs(torque[1])});
  if (lean > options_.fall_lean_rad) {
    result_.fell = true;
    // Past horizontal the planar model means nothing any more: the run diverged (a control rate far
    // too low for the plant, say), and says so.
    if (lean > M_PI_2) mark_diverged();
    return;
  }
  const int substeps = std::max(1, options_.physics_substeps);
  plant_.advance(state_, torque, control_dt_s_ / substeps, substeps);
  t_s_ += control_dt_s_;
  apply_pushes_and_measure();
}

void Simulation::mark_diverged() {
  result_.fell = result_.diverged = true;
  // A diverged run's maxima are unbounded, not the last finite ones (nor the zeros of a run that
  // diverged at once): reported as infinity (JSON null).
  constexpr double kInf = std::numeric_limits<double>::infinity();
  result_.max_lean_rad = result_.max_lean_over_plan_rad = result_.max_tracking_error_m = result_.max_torque_nm = kInf;
}

void Simulation::record_saturation(const ControlOutput& control) {
  SaturationLog& log = result_.saturation;
  if (control.lean_saturated && log.lean_steps++ == 0) log.first_lean_s = t_s_;
  log.torque_steps += control.torque_saturated;
}

SimulationResult simulate(const Robot& robot, const Reference& reference, const SimulationOptions& options) {
  Simulation sim(robot, initial_state(reference, options), reference.start_time_s(), options);
  // The whole log at once: growing it step by step costs more than the physics.
  if (options.record_log)
    sim.reserve_log(static_cast<std::size_t>((reference.end_time_s() - reference.start_time_s() + options.settle_s) *
                                             robot.model().control_rate_hz) +
                    2);
  const FlatConstants& k = sim.constants();
  ActiveReference active{&reference, std::nullopt};
  std::vector<double> recovery_solve_us;
  int recoveries = 0;
  double last_trigger_s = -1e9;
  DisturbanceDetector detector(options.recovery);
  const Limits& limits = robot.limits();
  double lean_limit = limits.command_lean_rad();  // recovery may command up to the emergency plans' limit
  const double control_dt = robot.control_period_s(), t0 = reference.start_time_s();
  for (long step = 0; !sim.fell(); ++step) {
    const double t = t0 + step * control_dt;
    if (t > std::max(reference.end_time_s(), active.end_s()) + options.settle_s + 1e-9) break;
    const PlanarState& measured = sim.measured();
    PlanarState ref = active.at(t);
    const bool disturbed = options.recover && detector.disturbed(ref, measured, t);
    if (disturbed && t - last_trigger_s > 0.2) {
      // Stop from the measured state. Lean acceleration is not measured: the stop starts from zero
      // and lets the balancer absorb the rest.
      const auto begin = std::chrono::steady_clock::now();
      const StoppingTrajectory stop =
          stopping_trajectory(k, measured, limits.normal.lean_limit_rad, limits.emergency_plan_lean_rad());
      recovery_solve_us.push_back(
          std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - begin).count());
      if (stop.status == SolveStatus::kOk) {
        active.stop = Reference::from_chain(Chain{{stop.segment}, t}, k);
        lean_limit = limits.recovery_command_lean_rad();
        ++recoveries;
        ref = active.at(t);
      }
      last_trigger_s = t;
    }
    sim.step(ref, lean_limit, active.stop.has_value());
  }
  SimulationResult result = sim.result();
  result.recoveries = recoveries;
  result.recovery_solve_us = std::move(recovery_solve_us);
  const PlanarState goal = active.at(1e300);
  if (!result.log.empty()) {
    const LogRow& last = result.log.back();
    result.final_error_m = std::hypot(last.x.x_m - goal.x.x_m, last.y.x_m - goal.y.x_m);
  }
  return result;
}

}  // namespace flatnav
