#pragma once
// `flatnav simulate` (execute a trajectory CSV in the simulated ballbot) and
// `flatnav recover` (the stopping trajectory alone).

#include <array>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include "flatnav/sim/simulator.hpp"

namespace flatnav::apps {

struct SimulateOptions {
  std::string trajectory_path;
  std::string out_path;
  std::string robot_path;
  std::string controller = "cascaded";
  std::string initial_lean_deg;     ///< "X,Y"
  std::string initial_velocity;     ///< "VX,VY"
  std::vector<std::string> pushes;  ///< "T,VX,VY" each
  bool recover = false;
  std::string map_path;
  std::string svg_path;
  std::optional<unsigned> seed;  ///< Of the IMU noise: refused without imu_noise_deg > 0 (no effect); default 1.
  double imu_noise_deg = 0.0;
  int control_delay_steps = 0;
};

int run_simulate(const SimulateOptions& options, std::ostream& out, std::ostream& err);

struct RecoverOptions {
  std::string lean_deg;       ///< "X,Y", required
  std::string velocity;       ///< "VX,VY", required
  std::string lean_rate_deg;  ///< "X,Y"
  std::string out_path;
  std::string robot_path;
  std::string svg_path;
  std::optional<double> duration_s;
  std::optional<double> dt_s;
};

int run_recover(const RecoverOptions& options, std::ostream& out, std::ostream& err);

}  // namespace flatnav::apps
