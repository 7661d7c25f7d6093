#pragma once
// One executed trip as plain data, for the formats that record it (the trip bag, the trip picture):
// the map, the simulation log, the plans and re-plans, the pushes. The caller fills it from its trip
// (`flatnav run` from a TripResult), so that the formats know nothing of the navigator.

#include <array>
#include <string>
#include <vector>

#include "flatnav/maps/clearance.hpp"
#include "flatnav/maps/occupancy_grid.hpp"
#include "flatnav/primitives/chain.hpp"
#include "flatnav/primitives/flat_map.hpp"
#include "flatnav/primitives/limits.hpp"
#include "flatnav/sim/simulator.hpp"

namespace flatnav::io {

/// A plan the trip followed from t_s on (its first plan, or a re-plan), or a re-plan that failed.
struct TripEvent {
  double t_s = 0.0;
  std::array<double, 2> position_m{};  ///< Where the robot was.
  std::string event;                   ///< "plan ok", "rejoin ok", "search goal unreachable", ...
  const Chain* plan = nullptr;         ///< The plan followed from t_s; null when the re-plan failed.
  double planning_ms = 0.0;            ///< Reported only with a plan.
};

/// What a trip's bag and picture show. The referenced map, field, log and plans must outlive its use.
struct TripRecord {
  const OccupancyGrid* grid = nullptr;
  const ClearanceField* field = nullptr;
  FlatConstants constants;
  Limits limits;
  double footprint_radius_m = 0.0;
  const std::vector<LogRow>* log = nullptr;  ///< The simulated robot's true state, every control period.
  std::vector<TripEvent> events;             ///< In time order; the first plan first.
  std::vector<Push> pushes;
  double duration_s = 0.0;  ///< Pushes after it are left out.
  std::string verdict;      ///< "reached the goal", "fell", ...: the picture's title says it.
};

}  // namespace flatnav::io
