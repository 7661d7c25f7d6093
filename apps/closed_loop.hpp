#pragma once
// The closed loop end to end: plan on a map, execute the plan in the
// simulation, re-plan from the measured state when the robot is pushed or
// drifts, and stop at the goal. A push first tries to rejoin the plan (one
// regenerated segment, well inside a control step); when that cannot be done
// the robot follows a stopping trajectory checked against the map (up to the
// emergency lean limit if the normal one would hit something) and then plans
// again from where it stopped. Builds on the planner and the simulation.

#include <array>
#include <cmath>
#include <memory>
#include <vector>

#include "flatnav/maps/clearance.hpp"
#include "flatnav/maps/occupancy_grid.hpp"
#include "flatnav/planner/lattice_planner.hpp"
#include "flatnav/sim/simulator.hpp"

namespace flatnav::apps {

/// What every trip on one map shares, built once: the map, its clearance field, the planning map
/// and the primitive library. Plans, rejoins and stops clear the footprint by a tracking margin
/// (the controller follows a plan within a few centimetres), like an inflation layer.
class NavigationWorld {
 public:
  NavigationWorld(const RobotModel& robot, OccupancyGrid grid, PrimitiveLibrary library, double tracking_margin_m = 0.1);
  NavigationWorld(const NavigationWorld&) = delete;
  NavigationWorld& operator=(const NavigationWorld&) = delete;

  [[nodiscard]] const RobotModel& robot() const { return robot_; }
  [[nodiscard]] const FlatConstants& constants() const { return k_; }
  [[nodiscard]] const OccupancyGrid& grid() const { return grid_; }
  [[nodiscard]] const ClearanceField& field() const { return *field_; }
  [[nodiscard]] const PlanningMap& planning_map() const { return *planning_; }
  [[nodiscard]] const PrimitiveLibrary& library() const { return library_; }
  [[nodiscard]] double setup_ms() const { return setup_ms_; }
  /// Footprint radius plus the tracking margin: what plans are checked with.
  [[nodiscard]] double planning_radius_m() const { return robot_.footprint_radius_m + tracking_margin_m_; }

 private:
  RobotModel robot_;
  FlatConstants k_;
  OccupancyGrid grid_;
  std::unique_ptr<ClearanceField> field_;
  std::unique_ptr<PlanningMap> planning_;
  PrimitiveLibrary library_;
  double tracking_margin_m_;
  double setup_ms_ = 0.0;
};

/// The planner as the loop uses it: a wider clearance margin than `flatnav plan`'s (0.6 m), and
/// plans that clear obstacles by their braking distance at the normal lean limit (0.47 m at
/// 0.9 m/s, 0.05 m at 0.3 m/s), so a push near a wall has room to be absorbed.
[[nodiscard]] inline PlannerOptions closed_loop_planner_options(const RobotModel& robot = {}) {
  PlannerOptions options;
  options.clearance_margin_m = 0.6;
  options.braking_decel_mps2 = robot.gravity_mps2 * std::tan(robot.lean_limit_rad);
  // The robot stands while it searches: where braking distances leave the lattice only its slow
  // primitives, the grid path's keyframes are sooner than a long search.
  options.max_expansions = 1500;
  return options;
}

struct TripOptions {
  ControllerKind controller = ControllerKind::kCascaded;
  std::vector<Push> pushes;
  unsigned seed = 1;
  double imu_noise_rad = 0.0;
  PlannerOptions planner = closed_loop_planner_options();
  double goal_tolerance_m = 0.1;    ///< Reached: this close to the goal, and slower than 0.05 m/s.
  double overtime_s = 40.0;         ///< Given up this long after the latest plan should have ended.
  double replan_position_error_m = 0.15;  ///< Tracking errors that trigger a re-plan.
  double replan_velocity_error_mps = 0.4;  ///< ... together with a drift of replan_drift_m.
  double replan_drift_m = 0.05;
  double replan_lean_error_rad = 0.0524;  // 3 degrees
};

/// How the loop answered: rejoined the plan (one regenerated segment), stopped (a map-checked stopping
/// trajectory, when no rejoin fits), or searched again (after such a stop, from rest).
enum class ReplanKind { kRejoin, kStop, kSearch };

/// One re-plan: when, where, how, and its wall time.
struct Replan {
  double t_s = 0.0;
  std::array<double, 2> position_m{};
  ReplanKind kind = ReplanKind::kRejoin;
  bool emergency = false;           ///< It needed the emergency lean limit.
  bool ok = true;                   ///< False: no stop or no plan could be found.
  double time_ms = 0.0;
};

struct TripResult {
  PlanStatus plan_status = PlanStatus::kOk;  ///< Of the first plan; the trip ran only when kOk.
  bool reached = false, fell = false, collided = false;
  double duration_s = 0.0;           ///< Simulated time until reached (or given up).
  double final_error_m = 0.0;
  double min_clearance_m = 0.0;      ///< Of the executed footprint, by the clearance field.
  double planning_time_ms = 0.0;     ///< First plan plus every re-plan.
  double first_plan_ms = 0.0;
  std::vector<Replan> replans;
  Chain first_plan;
  SimulationResult simulation;       ///< The log at the control rate.
};

/// What the loop does the control step it notices a disturbance: rejoin the plan, else stop.
struct Response {
  Replan replan;  ///< kRejoin or kStop; ok false when not even a stop could be computed.
  Chain plan;     ///< The new reference from t_s (the rejoined plan, or the stopping trajectory).
};

/// The response to a disturbance at t_s, measured state m, while following `plan`; within one control
/// step (see bench_closed_loop).
[[nodiscard]] Response respond_to_disturbance(const NavigationWorld& world, const Chain& plan, double t_s,
                                              const Measured& m);

/// The least footprint clearance over a simulation log, by the clearance field (<= 0: contact).
[[nodiscard]] double min_footprint_clearance_m(const ClearanceField& field, const std::vector<LogRow>& log,
                                               double footprint_radius_m);

/// A trip of a randomized campaign.
struct TripSpec {
  std::array<double, 2> start_m{}, goal_m{};
  std::vector<Push> pushes;
};

struct CampaignOptions {
  double min_distance_m = 3.0;    ///< Start to goal, straight line.
  double max_distance_m = 40.0;
  double min_clearance_m = 0.5;   ///< Of the footprint plus tracking margin at start and goal: room
                                  ///< to absorb a push there.
  double push_probability = 0.5;  ///< Per trip: pushed once (and again with this probability squared).
  double max_push_mps = 0.5;      ///< Pushes are 0.2 m/s up to this, in a random direction.
  double first_push_s = 3.0;      ///< Pushes come between this and push_window_s.
  double push_window_s = 25.0;
};

/// `count` trips with start and goal in the same free-space component, seeded (same seed, same trips).
[[nodiscard]] std::vector<TripSpec> random_trips(const NavigationWorld& world, int count, unsigned seed,
                                                 const CampaignOptions& options = {});

[[nodiscard]] TripResult run_trip(const NavigationWorld& world, const std::array<double, 2>& start_m,
                                  const std::array<double, 2>& goal_m, const TripOptions& options);

}  // namespace flatnav::apps
