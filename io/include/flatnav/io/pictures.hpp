#pragma once
// The commands' pictures, each an SVG document: a trajectory (`flatnav trajectory --svg`), a
// simulation against its plan (`flatnav simulate --svg`), a primitive library (`flatnav primitives
// --svg`), a plan on its map (`flatnav plan --svg`) and a campaign's histograms (`flatnav campaign`).
// The trip's picture is trip_svg.hpp.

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

/// The planned and executed paths over the map (`flatnav simulate --map --svg`).
[[nodiscard]] std::string simulation_map_svg(const std::string& title, const OccupancyGrid& grid,
                                             const ClearanceField& field, double footprint_radius_m,
                                             const std::vector<TrajectorySample>& plan, const SimulationResult& result);

/// A stopping trajectory (`flatnav recover --svg`): the path from above and the combined lean over time.
[[nodiscard]] std::string stop_svg(const std::vector<TrajectorySample>& samples);

/// One panel per start speed (first direction), every primitive from that start velocity drawn.
[[nodiscard]] std::string library_svg(const FlatConstants& k, const PrimitiveLibrary& library);

/// A plan as its picture shows it. The referenced map, field, chain and points must outlive the call.
struct PlanPicture {
  const OccupancyGrid* grid = nullptr;
  const ClearanceField* field = nullptr;
  double footprint_radius_m = 0.0;
  FlatConstants constants;
  Limits limits;
  const Chain* chain = nullptr;                                     ///< The plan.
  const std::vector<std::array<double, 2>>* keyframes_m = nullptr;  ///< Its keyframes' positions.
  const std::vector<std::array<float, 2>>* reach_m = nullptr;       ///< The search's expanded positions.
};

/// The plan over the map, coloured by speed, with the keyframes and the search's reach; below it the
/// lean and the speed over time against their limits.
[[nodiscard]] std::string plan_svg(const std::string& title, const PlanPicture& plan);

/// A campaign's figures per controller (index c of every vector: controllers[c]'s trips).
struct CampaignPicture {
  std::string title;
  std::vector<std::string> controllers;
  std::vector<std::vector<double>> lean_over_plan_deg;  ///< Unpushed trips: executed minus planned lean, max per trip.
  std::vector<std::vector<double>> tracking_cm;         ///< Unpushed trips: tracking error, max per trip.
  std::vector<std::vector<double>> pushed_lean_deg;     ///< Pushed trips: executed lean, max per trip.
  std::vector<std::vector<double>> replan_ms;           ///< Every re-plan's wall time.
  std::vector<std::vector<double>> duration_s;          ///< Every trip's duration.
  double lean_over_plan_limit_deg = 0.0;                ///< The limits drawn over the histograms.
  double tracking_target_cm = 0.0;
  double emergency_lean_deg = 0.0;
};

/// One histogram panel per figure, the same bins for every controller, one colour per controller,
/// the limits as dashed lines.
[[nodiscard]] std::string campaign_svg(const CampaignPicture& campaign);

}  // namespace flatnav::io
