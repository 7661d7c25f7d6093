#pragma once
// Motion primitives on a state lattice: positions on a grid, keyframe
// velocities from a discrete set (speeds x directions, the ballbot is
// omnidirectional), lean, lean rate and lean acceleration zero at lattice
// states. A primitive joins two lattice states with one nonic per axis (all
// ten conditions fixed) of the shortest duration that keeps the combined lean
// and the speed within the robot's limits. Primitives are translation
// invariant: S(0) = 0 and displacements are multiples of the resolution, so one
// library serves the whole map.

#include <array>
#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "flatnav/primitives/flat_map.hpp"
#include "flatnav/primitives/limits.hpp"
#include "flatnav/primitives/robot_model.hpp"
#include "flatnav/primitives/segment.hpp"
#include "flatnav/primitives/status.hpp"

namespace flatnav {

struct LatticeConfig {
  double resolution_m = 0.1;
  std::vector<double> speeds_mps{0.0, 0.3, 0.6,
                                 0.9};  ///< 0 first; below the speed limit leaves room for the lean coupling.
  int directions = 16;
  std::vector<double> durations_s{1.0, 2.0, 4.0};       ///< Nominal durations that set the displacements of moving
                                                        ///< primitives (4 s lets 0.9 m/s stop within 5 degrees).
  std::vector<double> rest_steps_m{0.2, 0.5, 1.0};      ///< Step lengths of rest-to-rest primitives.
  double lean_limit_rad = RobotModel{}.lean_limit_rad;  ///< The robot's limits (default_lattice sets them).
  double speed_limit_mps = RobotModel{}.speed_limit_mps;

  /// kOk, or kInvalidInput and what is wrong.
  [[nodiscard]] Validation validate() const;

 private:
  [[nodiscard]] std::string first_problem() const;
};

/// The default lattice for a robot: its limits, and the default speeds as fractions of its speed limit.
[[nodiscard]] LatticeConfig default_lattice(const RobotModel& robot);

/// The discrete keyframe velocities: index 0 is rest, then speed-major, direction-minor.
[[nodiscard]] std::vector<std::array<double, 2>> lattice_velocities(const LatticeConfig& config);

struct Primitive {
  int id = 0;
  std::array<double, 2> start_velocity_mps{};
  std::array<double, 2> end_velocity_mps{};
  std::array<double, 2> displacement_m{};  ///< Multiple of the resolution.
  double duration_s = 0.0;
  double cost = 0.0;      ///< What the planner minimizes: the duration in seconds.
  PlanarSegment segment;  ///< S_x(0) = S_y(0) = 0.
};

struct PrimitiveLibrary {
  LatticeConfig lattice;
  std::vector<Primitive> primitives;

  /// The limits every primitive keeps, and so every plan made of them.
  [[nodiscard]] ChainLimits limits() const { return {lattice.lean_limit_rad, lattice.speed_limit_mps}; }
};

struct GenerationReport {
  int candidates = 0;
  int infeasible = 0;  ///< Candidates no duration up to 100 s could fit within the limits.
  int pruned = 0;      ///< Duplicates (same velocities and displacement), and detours: primitives that
                       ///< need more than 2.5 times their nominal duration (they loop to lose time).
};

/// Generates the library on `threads` threads (0: all cores). Progress on `progress` when non-null.
/// Called now and then during generation (from one worker thread, after the first second) with
/// the candidates solved so far and their total.
using GenerationProgress = std::function<void(std::size_t done, std::size_t total)>;

[[nodiscard]] PrimitiveLibrary generate_library(const FlatConstants& k, const LatticeConfig& config,
                                                GenerationReport* report = nullptr, int threads = 0,
                                                const GenerationProgress& progress = {});

/// Online regeneration: the segment from a measured state (any position, velocity, lean, lean rate,
/// lean acceleration) to a lattice state (position, velocity; lean, lean rate and lean acceleration
/// zero), solved at `duration_s` and stretched when the lean or speed limit needs it.
struct Regenerated {
  SolveStatus status = SolveStatus::kInvalidInput;
  PlanarSegment segment;
};
[[nodiscard]] Regenerated regenerate_primitive(const FlatConstants& k, const PlanarState& from,
                                               const std::array<double, 2>& to_position_m,
                                               const std::array<double, 2>& to_velocity_mps, double lean_limit_rad,
                                               double speed_limit_mps, double duration_s);

/// The shortest duration (within 1%) of that segment which meets both limits, searched around guess_s;
/// what generation uses. kLeanLimitUnreachable when none up to 100 s does.
[[nodiscard]] Regenerated shortest_primitive(const FlatConstants& k, const PlanarState& from,
                                             const std::array<double, 2>& to_position_m,
                                             const std::array<double, 2>& to_velocity_mps, double lean_limit_rad,
                                             double speed_limit_mps, double guess_s);

}  // namespace flatnav
