#pragma once
// The closed loop: the plant at physics rate, a controller at the control
// rate, pushes, optional IMU noise and control delay, and recovery by a
// stopping trajectory. Pure: same inputs (and seed), same log.

#include <deque>
#include <optional>
#include <random>
#include <vector>

#include "flatnav/control/disturbance.hpp"
#include "flatnav/control/reference.hpp"
#include "flatnav/sim/controllers.hpp"
#include "flatnav/sim/dynamics.hpp"

namespace flatnav {

/// At t_s, (vx, vy) m/s is added to the velocity of ball and body together.
struct Push {
  double t_s = 0.0;
  double vx_mps = 0.0;
  double vy_mps = 0.0;
};

struct SimulationOptions {
  ControllerKind controller = ControllerKind::kCascaded;
  int physics_substeps = 4;  ///< RK4 steps per control period (2 kHz at 500 Hz control).
  std::vector<Push> pushes;
  std::optional<std::array<double, 2>> initial_lean_rad;  ///< Overrides the reference's first state.
  std::optional<std::array<double, 2>> initial_velocity_mps;
  bool recover = false;            ///< Replace the reference by a stopping trajectory on a disturbance.
  double settle_s = 3.0;           ///< Simulated time after the last reference ends.
  DisturbanceThresholds recovery;  ///< Tracking errors that trigger the stop.
  double fall_lean_rad = 0.349;    ///< 20 degrees: fallen.
  double imu_noise_rad = 0.0;      ///< Std dev on the measured lean (and /dt-scaled rate); 0: off.
  int control_delay_steps = 0;     ///< Torque applied this many control periods late.
  bool record_log = true;          ///< Keep the log (false: only the summary, as benchmarks time it).
  unsigned seed = 1;
  PlantOptions plant;
};

struct LogRow {
  double t_s = 0.0;
  AxisState x, y;  ///< True state (lean_accel unset).
  double ref_x_m = 0.0, ref_y_m = 0.0;
  double torque_x_nm = 0.0, torque_y_nm = 0.0;
  bool recovering = false;
  double ref_lean_x_rad = 0.0, ref_lean_y_rad = 0.0;  ///< The planned lean being tracked.
  bool lean_saturated = false;  ///< The commanded lean was cut back to the active limit this period.
};

/// When the controller's limits acted during a run: the commanded lean (cut back to the active lean
/// limit) and the drive torque.
struct SaturationLog {
  long lean_steps = 0;         ///< Control periods with the lean command cut back.
  double first_lean_s = -1.0;  ///< When it first happened (-1: never).
  long torque_steps = 0;       ///< Control periods with a torque at max_torque_nm.
};

struct SimulationResult {
  std::vector<LogRow> log;
  bool fell = false;
  /// The state stopped being finite, or the lean passed horizontal, out of the model's range (counted
  /// as fallen too); the maxima are then infinite.
  bool diverged = false;
  double max_lean_rad = 0.0;
  /// The largest executed combined lean past the planned combined lean at the same instant.
  double max_lean_over_plan_rad = 0.0;
  double max_tracking_error_m = 0.0;
  double final_error_m = 0.0;  ///< From the last reference's final position.
  double max_torque_nm = 0.0;
  int recoveries = 0;
  SaturationLog saturation;
  std::vector<double> recovery_solve_us;  ///< Wall time of each stopping-trajectory solve.
};

/// The plant and its controller, one control period at a time, for a supervisor that decides what
/// to track (simulate() below, or a closed loop that re-plans). Pushes, IMU noise and control delay
/// come from the options; options.recover, settle_s and the recovery thresholds are the supervisor's.
class Simulation {
 public:
  /// Starts at time t0_s in the given state of both axes (lean acceleration ignored).
  Simulation(const Robot& robot, const PlanarState& initial, double t0_s, const SimulationOptions& options);

  [[nodiscard]] double time_s() const { return t_s_; }
  /// What the controller sees now: the state with IMU noise; lean acceleration 0 (not measured).
  [[nodiscard]] const PlanarState& measured() const { return measured_; }
  /// The true state now.
  [[nodiscard]] PlanarState true_state() const;
  [[nodiscard]] bool fell() const { return result_.fell; }
  [[nodiscard]] const SimulationResult& result() const { return result_; }
  [[nodiscard]] const FlatConstants& constants() const { return plant_.constants; }
  /// Room for this many log rows (one per control period), so that stepping never reallocates.
  void reserve_log(std::size_t rows) { result_.log.reserve(rows); }

  /// One control period tracking `reference` (its state at time_s()); `lean_command_limit_rad` bounds
  /// the lean the cascaded outer loop may ask for; `recovering` is logged. No-op once fallen.
  void step(const PlanarState& reference, double lean_command_limit_rad, bool recovering);
  /// A push as it happens (a node's push topic): adds (vx, vy) m/s to the ball now, before the next
  /// step; the measured speed shows it at once. Not finite: ignored.
  void push_now(double vx_mps, double vy_mps);

 private:
  void apply_pushes_and_measure();
  void apply_push(double vx_mps, double vy_mps);
  void mark_diverged();
  void record_saturation(const ControlOutput& control);

  const Plant plant_;
  const SimulationOptions options_;
  Controller controller_;
  double control_dt_s_, t_s_;
  std::mt19937 rng_;
  std::normal_distribution<double> noise_{0.0, 1.0};
  std::deque<std::array<double, 2>> delayed_;
  PlantState state_;
  std::vector<Push> pushes_;
  std::size_t next_push_ = 0;
  PlanarState measured_;
  SimulationResult result_;
};

/// Tracks the reference from its first state to its end plus options.settle_s, recovering by a
/// stopping trajectory when options.recover and the tracking error passes the thresholds.
[[nodiscard]] SimulationResult simulate(const Robot& robot, const Reference& reference,
                                        const SimulationOptions& options);

}  // namespace flatnav
