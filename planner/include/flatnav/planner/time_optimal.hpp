#pragma once
// Time-optimal path parameterization: the least time any trajectory needs to
// follow a given path from rest to rest when its speed is at most a limit and
// each axis's acceleration at most another (the robot's speed limit, and
// g tan(lean limit): the acceleration a steady lean gives). A plan's duration
// over this bound along its own path is what its timing costs, whatever route
// it took. Numerical, on the path's points in order: the speed each point's
// curvature allows, then a backward pass of the hardest braking and a forward
// pass of the hardest acceleration, each step at one acceleration feasible at
// its first point.

#include <array>
#include <span>
#include <vector>

#include "flatnav/primitives/chain.hpp"

namespace flatnav {

struct PathTimingLimits {
  double speed_mps = 1.0;   ///< |v| at most this.
  double accel_mps2 = 0.0;  ///< |a_x| and |a_y| each at most this.
};

/// A point of a path with its first two derivatives by arc length.
struct PathPoint {
  std::array<double, 2> position_m{};
  std::array<double, 2> tangent{};          ///< Unit.
  std::array<double, 2> curvature_per_m{};  ///< d(tangent)/ds: normal to it, of length 1 / radius.
  bool cusp = false;                        ///< The path turns back here: any timing stops.
};

struct PathTiming {
  double duration_s = 0.0;
  double length_m = 0.0;
  std::vector<double> speed_mps;  ///< At each point of the path given.
};

/// The path a chain's ball follows, a point every dt_s: tangent and curvature from its velocity and
/// acceleration there (the acceleration a central difference over 0.1 ms). Points slower than 1 mm/s
/// take the geometry of the next faster one, and mark a cusp where the travel turns back across them.
[[nodiscard]] std::vector<PathPoint> path_of(const FlatConstants& k, const Chain& chain, double dt_s);

/// The time-optimal timing of `path` from rest at its first point to rest at its last.
[[nodiscard]] PathTiming time_optimal_timing(std::span<const PathPoint> path, const PathTimingLimits& limits);

}  // namespace flatnav
