#pragma once
// `flatnav plan`: a trajectory on a map from a start at rest to a goal at rest.

#include <iosfwd>
#include <optional>
#include <string>

namespace flatnav::apps {

struct PlanOptions {
  std::string map_path;
  std::string start;            ///< "X,Y"
  std::string goal;             ///< "X,Y"
  std::string out_path;
  std::string robot_path;
  std::string primitives_path;  ///< Empty: the default library, built in memory.
  std::string svg_path;
  std::string planner = "lattice";
  double time_budget_ms = 2000.0;
  double heuristic_weight = 2.0;
};

int run_plan(const PlanOptions& options, std::ostream& out, std::ostream& err);

}  // namespace flatnav::apps
