#pragma once
// The commands' pictures, each an SVG document: a trajectory (`flatnav trajectory --svg`), a
// simulation against its plan (`flatnav simulate --svg`), a primitive library (`flatnav primitives
// --svg`) and a plan on its map (`flatnav plan --svg`). The trip's picture is trip_svg.hpp.

#include <array>
#include <string>
#include <vector>

#include "flatnav/maps/clearance.hpp"
#include "flatnav/maps/occupancy_grid.hpp"
#include "flatnav/primitives/chain.hpp"
#include "flatnav/primitives/keyframe.hpp"
#include "flatnav/primitives/lattice.hpp"
#include "flatnav/primitives/limits.hpp"
#include "flatnav/sim/simulator.hpp"

namespace flatnav::io {

/// The ball path from above with the keyframes, position, velocity and lean over time (lean against
/// lean_limit_rad).
[[nodiscard]] std::string trajectory_svg(const std::vector<TrajectorySample>& samples,
                                         const std::vector<Keyframe>& keyframes, double lean_limit_rad);

/// The planned, tracked and executed paths from above, position, combined lean (against the normal
/// limit) and drive torque over time; titled as fallen when the robot fell.
[[nodiscard]] std::string simulation_svg(const std::vector<TrajectorySample>& plan, const SimulationResult& result,
                                         const Limits& limits);

/// One panel per start speed (first direction), every primitive from that start velocity drawn.
[[nodiscard]] std::string library_svg(const FlatConstants& k, const PrimitiveLibrary& library);

/// A plan as its picture shows it. The referenced map, field, chain and points must outlive the call.
struct PlanPicture {
  const OccupancyGrid* grid = nullptr;
  const ClearanceField* field = nullptr;
  double footprint_radius_m = 0.0;
  FlatConstants constants;
  Limits limits;
  const Chain* chain = nullptr;                                 ///< The plan.
  const std::vector<std::array<double, 2>>* keyframes_m = nullptr;  ///< Its keyframes' positions.
  const std::vector<std::array<float, 2>>* reach_m = nullptr;       ///< The search's expanded positions.
};

/// The plan over the map, coloured by speed, with the keyframes and the search's reach; below it the
/// lean and the speed over time against their limits.
[[nodiscard]] std::string plan_svg(const std::string& title, const PlanPicture& plan);

}  // namespace flatnav::io
