#pragma once
// Primitive library files (YAML, SI units):
//
//   format: flatnav-primitives/1
//   robot: {...the parameters used...}
//   lattice: {resolution_m: 0.1, speeds_mps: [...], directions: 16, durations_s: [...],
//             rest_steps_m: [...], lean_limit_deg: 5, speed_limit_mps: 1}
//   primitives:
//     - id: 0
//       start_velocity: [vx, vy]      # m/s
//       end_velocity: [vx, vy]
//       displacement: [dx, dy]        # m, a multiple of the resolution
//       duration_s: T
//       cost: T                       # what the planner minimizes: the duration, s
//       coefficients_x: [c0, ..., c9] # S_x(s) = sum c_k s^k, s = t/T, S in metres, S_x(0) = 0
//       coefficients_y: [c0, ..., c9]
//
// Numbers are written with 17 significant digits: a round trip is exact.
// Lattice files (`--lattice`) hold the `lattice` map's keys at the top level.

#include <string>

#include "flatnav/primitives/lattice.hpp"
#include "flatnav/primitives/robot.hpp"
#include "flatnav/primitives/robot_model.hpp"

namespace flatnav {

struct LibraryFile {
  RobotModel robot;
  PrimitiveLibrary library;
};

[[nodiscard]] std::string library_to_yaml(const RobotModel& robot, const PrimitiveLibrary& library);
[[nodiscard]] LibraryFile parse_library_yaml(const std::string& text, const std::string& source);
[[nodiscard]] LibraryFile read_library_yaml(const std::string& path);

/// The library of the file at `path`, checked against `robot`, or the default lattice's, generated in
/// memory, when `path` is empty. A library made for another robot, or other limits, than `robot` is
/// bad input: the InputError names the first key that differs.
[[nodiscard]] PrimitiveLibrary load_library(const std::string& path, const Robot& robot);

/// A lattice file; absent keys keep the defaults; limits default to the robot's.
[[nodiscard]] LatticeConfig parse_lattice_yaml(const std::string& text, const std::string& source,
                                               const RobotModel& robot);
[[nodiscard]] LatticeConfig read_lattice_yaml(const std::string& path, const RobotModel& robot);

}  // namespace flatnav
