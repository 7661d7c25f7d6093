#pragma once
// `flatnav plan`: a trajectory on a map from a start at rest to a goal (at rest, or moving).

#include <iosfwd>
#include <optional>
#include <string>

#include "flatnav/maps/clearance.hpp"
#include "flatnav/maps/occupancy_grid.hpp"
#include "flatnav/planner/lattice_planner.hpp"
#include "flatnav/planner/margin.hpp"
#include "flatnav/planner/planning_problem.hpp"
#include "flatnav/primitives/robot.hpp"

namespace flatnav::apps {

struct PlanOptions {
  std::string map_path;
  std::string start;          ///< "X,Y"
  std::string goal;           ///< "X,Y"
  std::string goal_velocity;  ///< "VX,VY"; empty: at rest
  std::string out_path;
  std::string robot_path;
  std::string primitives_path;  ///< Empty: the default library, built in memory. Lattice only.
  std::string svg_path;
  std::string planner = "lattice";  ///< lattice, ompl-rrtconnect, ompl-bitstar, ompl-prmstar
  bool anytime = false;
  double time_budget_ms = Termination{}.time_budget_ms;
  std::optional<double> heuristic_weight;  ///< Lattice only (refused with OMPL, where it has no effect); default 2.
  double keyframe_spacing_m = kDefaultKeyframeSpacing_m;  ///< PlannerOptions::keyframe_spacing_m (0: off).
  double margin_m = kDefaultMargin_m;                     ///< plan_keeping_margin's margin (0: none).
};

int run_plan(const PlanOptions& options, std::ostream& out, std::ostream& err);

}  // namespace flatnav::apps
