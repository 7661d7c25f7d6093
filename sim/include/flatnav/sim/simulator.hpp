#pragma once
// The closed loop: the plant at physics rate, a controller at the control
// rate, pushes, optional IMU noise and control delay, and recovery by a
// stopping trajectory. Pure: same inputs (and seed), same log.

#include <optional>
#include <vector>

#include "flatnav/sim/controllers.hpp"
#include "flatnav/sim/dynamics.hpp"
#include "flatnav/sim/reference.hpp"

namespace flatnav {

/// At t_s, (vx, vy) m/s is added to the velocity of ball and body together.
struct Push {
  double t_s = 0.0;
  double vx_mps = 0.0;
  double vy_mps = 0.0;
};

struct SimulationOptions {
  ControllerKind controller = ControllerKind::kCascaded;
  int physics_substeps = 4;                       ///< RK4 steps per control period (2 kHz at 500 Hz control).
  std::vector<Push> pushes;
  std::optional<std::array<double, 2>> initial_lean_rad;      ///< Overrides the reference's first state.
  std::optional<std::array<double, 2>> initial_velocity_mps;
  bool recover = false;                           ///< Replace the reference by a stopping trajectory on a disturbance.
  double settle_s = 3.0;                          ///< Simulated time after the last reference ends.
  double recovery_position_error_m = 0.15;        ///< Tracking errors that count as a disturbance.
  double recovery_velocity_error_mps = 0.25;
  double recovery_lean_error_rad = 0.0524;        ///< 3 degrees
  double fall_lean_rad = 0.349;                   ///< 20 degrees: fallen.
  double imu_noise_rad = 0.0;                     ///< Std dev on the measured lean (and /dt-scaled rate); 0: off.
  int control_delay_steps = 0;                    ///< Torque applied this many control periods late.
  unsigned seed = 1;
  PlantOptions plant;
};

struct LogRow {
  double t_s = 0.0;
  AxisState x, y;          ///< True state (lean_accel unset).
  double ref_x_m = 0.0, ref_y_m = 0.0;
  double torque_x_nm = 0.0, torque_y_nm = 0.0;
  bool recovering = false;
};

struct SimulationResult {
  std::vector<LogRow> log;
  bool fell = false;
  double max_lean_rad = 0.0;
  double max_tracking_error_m = 0.0;
  double final_error_m = 0.0;       ///< From the last reference's final position.
  double max_torque_nm = 0.0;
  int recoveries = 0;
  std::vector<double> recovery_solve_us;  ///< Wall time of each stopping-trajectory solve.
};

[[nodiscard]] SimulationResult simulate(const RobotModel& robot, const Reference& reference,
                                        const SimulationOptions& options);

}  // namespace flatnav
