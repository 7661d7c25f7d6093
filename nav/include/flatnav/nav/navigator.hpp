#pragma once
// Navigation: a plan on a map, followed control step by control step, and
// answered when the robot is pushed or drifts. A push first tries to rejoin
// the plan (one regenerated segment, well inside a control step); when that
// cannot be done the robot follows a stopping trajectory checked against the
// map (up to the emergency lean limit if the normal one would hit something;
// for the bare footprint if none keeps the tracking margin), a push during a
// stop gets a new stop, and once stopped it plans again from where it stands
// (stepping back out of the tracking margin first if it ended inside). The
// Navigator holds that policy; run_trip drives it through the simulated ballbot.

#include <array>
#include <cmath>
#include <memory>
#include <optional>
#include <vector>

#include "flatnav/maps/clearance.hpp"
#include "flatnav/maps/occupancy_grid.hpp"
#include "flatnav/planner/lattice_planner.hpp"
#include "flatnav/primitives/robot.hpp"
#include "flatnav/sim/disturbance.hpp"
#include "flatnav/sim/reference.hpp"
#include "flatnav/sim/simulator.hpp"

namespace flatnav {

/// What every trip on one map shares, built once: the map, its clearance field, the planning map
/// and the primitive library. Plans, rejoins and stops clear the footprint by a tracking margin
/// (the controller follows a plan within a few centimetres), like an inflation layer.
class NavigationWorld {
 public:
  NavigationWorld(const Robot& robot, OccupancyGrid grid, PrimitiveLibrary library, double tracking_margin_m = 0.1);
  NavigationWorld(const NavigationWorld&) = delete;
  NavigationWorld& operator=(const NavigationWorld&) = delete;

  [[nodiscard]] const Robot& robot() const { return robot_; }
  [[nodiscard]] const Limits& limits() const { return robot_.limits(); }
  [[nodiscard]] const FlatConstants& constants() const { return robot_.flat(); }
  [[nodiscard]] const OccupancyGrid& grid() const { return grid_; }
  [[nodiscard]] const ClearanceField& field() const { return *field_; }
  [[nodiscard]] const PlanningMap& planning_map() const { return *planning_; }
  [[nodiscard]] const PrimitiveLibrary& library() const { return library_; }
  [[nodiscard]] double setup_ms() const { return setup_ms_; }
  /// Footprint radius plus the tracking margin: what plans are checked with.
  [[nodiscard]] double planning_radius_m() const { return robot_.footprint_radius_m() + tracking_margin_m_; }

 private:
  Robot robot_;
  OccupancyGrid grid_;
  std::unique_ptr<ClearanceField> field_;
  std::unique_ptr<PlanningMap> planning_;
  PrimitiveLibrary library_;
  double tracking_margin_m_;
  double setup_ms_ = 0.0;
};

/// The planner as the loop uses it: a wider clearance margin than `flatnav plan`'s (0.6 m), also on
/// the grid path, and plans that clear obstacles by their braking distance at the normal lean limit
/// (0.47 m at 0.9 m/s, 0.05 m at 0.3 m/s), so a push near a wall has room to be absorbed.
[[nodiscard]] inline PlannerOptions closed_loop_planner_options(const Robot& robot = {}) {
  PlannerOptions options;
  options.objective.clearance_margin_m = 0.6;
  options.objective.braking_decel_mps2 = robot.limits().accel_mps2();
  // The grid path keeps off walls too: hugging them, a sideways push of 0.3-0.45 m/s beside a shelf
  // touched it (2-6 trips in 1,000; none in 9,000 with this).
  options.objective.grid_clearance_cost = true;
  // Where braking distances leave the lattice only its slow primitives, the grid path's keyframes
  // are sooner than a long search.
  options.termination.max_expansions = 3000;
  // The weighted search as it was before flatnav plan's faster settings: with the 1 s goal slack the
  // LQR balancer's pushed trips kept the emergency lean on 98.8% of them (campaign seed 9, 99.3%
  // without) and one touched a wall (seed 7); with the clearance-aware heuristic as well, 98.8% on
  // seed 8 (99.3% without) and one inverse-dynamics contact on seed 9 (none without). Which path the
  // weighted search finds decides where the pushes land.
  options.goal_slack_s = 0.0;
  options.clearance_aware_heuristic = false;
  // The chain through the search's keyframes only, as the search left them: the balancers follow its
  // gentler lean. With flatnav plan's brisk ramps and divided intervals, trips take 15% less time but
  // the cascaded balancer leans up to 0.42 deg past the plan where it starts and stops (1,000-trip
  // campaign, seed 10; the limit is 0.25 deg).
  options.keyframe_spacing_m = 0.0;
  options.ramp_keyframes = false;
  options.pull_waypoints = false;
  return options;
}

/// The navigation policy's knobs.
struct NavigatorOptions {
  PlannerOptions planner = closed_loop_planner_options();
  /// Searches from rest after a stop cap the lattice lower (the robot stands, just pushed, waiting):
  /// the grid path's keyframes come sooner. The first plan keeps planner.termination.max_expansions: the
  /// lattice's paths keep off walls where the grid path's hug them.
  long replan_max_expansions = 1500;
  double goal_tolerance_m = 0.1;    ///< Reached: this close to the goal, and slower than 0.05 m/s.
  double overtime_s = 40.0;         ///< Given up this long after the latest plan should have ended.
  /// Tracking errors that trigger a re-plan. The velocity error counts at once (no drift first): on
  /// campaign seed 10 a 0.27 m/s push toward a box corner 0.17 m off, under the inverse-dynamics
  /// balancer, was seen only at 0.15 m with 0.4 m/s after 1 cm (0.46 s on), and after 0.04 s with
  /// 0.2 m/s after 1 cm, and touched either way; seen at once, a turned braking stop clears it. The
  /// velocity threshold rises above a noisy sensor's jitter (DisturbanceDetector).
  DisturbanceThresholds replan{.position_error_m = 0.15, .velocity_error_mps = 0.2, .drift_m = 0.0, .lean_error_rad = 0.0524,
                               .velocity_noise_sigmas = 4.0};
  double retry_search_s = 1.0;      ///< After a search from rest found nothing, the next one waits this long.
};

/// One trip through the simulation: the navigator's options and the simulated robot's.
struct TripOptions {
  NavigatorOptions navigation;
  ControllerKind controller = ControllerKind::kCascaded;
  std::vector<Push> pushes;
  unsigned seed = 1;
  double imu_noise_rad = 0.0;
  /// Simulated time after which a trip is given up whatever the navigator does (each new plan moves
  /// its own give-up time on, so a loop that keeps re-planning would otherwise never end).
  double max_duration_s = 900.0;
};

/// How the loop answered: rejoined the plan (one regenerated segment), stopped (a map-checked stopping
/// trajectory, when no rejoin fits), or searched again (after such a stop, from rest).
enum class ReplanKind { kRejoin, kStop, kSearch };
[[nodiscard]] constexpr const char* to_string(ReplanKind kind) {
  return kind == ReplanKind::kRejoin ? "rejoin" : kind == ReplanKind::kStop ? "stop" : "search";
}

/// One re-plan: when, where, how, and its wall time.
struct Replan {
  double t_s = 0.0;
  std::array<double, 2> position_m{};
  ReplanKind kind = ReplanKind::kRejoin;
  bool emergency = false;           ///< It needed the emergency lean limit.
  PlanStatus status = PlanStatus::kOk;  ///< kNoSafeStop: no stop; a search's own status when it failed.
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
  std::vector<Chain> replan_plans;   ///< The plan followed after replans[i] (the old one when it failed).
  SimulationResult simulation;       ///< The log at the control rate.
};

/// What the loop does the control step it notices a disturbance: rejoin the plan, else stop.
struct Response {
  Replan replan;  ///< kRejoin or kStop; status kNoSafeStop when not even a stop could be computed.
  Chain plan;     ///< The new reference from t_plan_s (the rejoined plan, or the stopping trajectory).
};

/// The response to a disturbance at t_plan_s, measured state m, while following `plan`; within one control
/// step (see bench_closed_loop). While `stopping` (`plan` is a stop) it is a new stop from m, never a
/// rejoin (that would drive back to the old stop's end).
[[nodiscard]] Response respond_to_disturbance(const NavigationWorld& world, const Chain& plan, double t_plan_s,
                                              const PlanarState& m, bool stopping = false);

/// The least footprint clearance over a simulation log, by the clearance field (<= 0: contact).
[[nodiscard]] double min_footprint_clearance_m(const ClearanceField& field, const std::vector<LogRow>& log,
                                               double footprint_radius_m);

/// What the navigator asks of the controller for one control step.
struct NavigatorStep {
  PlanarState reference{};  ///< The state to track now (valid when tracking).
  double lean_command_limit_rad = 0.0;   ///< The normal lean limit, or the recovery one (Limits::recovery_command_lean_rad).
  bool stopping = false;                 ///< Following a stopping trajectory.
  bool tracking = false;                 ///< False: no plan to follow (none yet, or lost).
  std::optional<Replan> replan;          ///< Set when this step re-planned.
};

/// Owns the plan to a goal and answers each control step from the measured state: the reference and
/// the lean command limit, and, on a disturbance, a rejoin or a map-checked stop; once stopped and
/// settled, a new search from rest where the robot stands (the robot waits for it).
class Navigator {
 public:
  /// The world must outlive the navigator.
  Navigator(const NavigationWorld& world, const std::array<double, 2>& goal_m, const NavigatorOptions& options);
  Navigator(NavigationWorld&&, const std::array<double, 2>&, const NavigatorOptions&) = delete;

  /// Plans from rest at position_m, starting at t_plan_s (the first plan of a trip); the navigator follows
  /// it when ok. A start inside the tracking margin (but clear for the bare footprint) first steps out
  /// of it: the plan's first segment, kept clear of the map for the bare footprint, so min_clearance_m
  /// is then negative; the status is then the search's from the step's end.
  PlanResult plan_from_rest(const std::array<double, 2>& position_m, double t_plan_s);
  /// Plans from the measured state at t_plan_s (a new goal or map while driving): a moving state is
  /// connected straight into the lattice, so the plan starts with the robot's own velocity and lean;
  /// when no plan leaves from it (or the robot is at rest), as plan_from_rest at its position.
  PlanResult plan_from_state(const PlanarState& measured, double t_plan_s);
  /// The answer for the control step at t_plan_s.
  [[nodiscard]] NavigatorStep respond(double t_plan_s, const PlanarState& measured);
  /// At the goal, slow, and past the plan's end (with the true or measured state at t_plan_s).
  [[nodiscard]] bool arrived(double t_plan_s, const PlanarState& state) const;
  /// The latest search after a stop found no plan: nowhere to go from here (the robot stands; the
  /// search is tried again every retry_search_s).
  [[nodiscard]] bool lost() const { return lost_; }
  /// Overtime past the current plan's end: when a driver should give up.
  [[nodiscard]] double give_up_time_s() const;
  [[nodiscard]] const Chain& plan() const { return plan_; }
  /// The push detector, with the noise floor it has measured.
  [[nodiscard]] const DisturbanceDetector& detector() const { return detector_; }
  /// Carries on the sensor noise floor another navigator measured (a new goal or map, the same robot).
  void keep_noise_floor_of(const DisturbanceDetector& previous) { detector_.keep_noise_floor_of(previous); }

 private:
  const NavigationWorld& world_;
  std::array<double, 2> goal_m_;
  /// The search from rest at position_m, with the lattice capped at max_expansions (and the budget
  /// at time_budget_ms, when given).
  PlanResult search(const std::array<double, 2>& position_m, double t_plan_s, long max_expansions,
                    std::optional<double> time_budget_ms = std::nullopt);
  /// Makes `plan`, started at t_plan_s, the one followed.
  void follow(const Chain& plan, double t_plan_s);

  NavigatorOptions options_;
  DisturbanceDetector detector_;
  Chain plan_;
  std::optional<Reference> reference_;
  bool stopping_ = false, lost_ = false;
  double last_replan_s_ = -1e9;
  double next_search_s_ = -1e9;
  // Until when the lean command may use the recovery limit: a rejoin at the emergency lean limit until
  // its segment ends, an emergency stop until the next search.
  double emergency_until_s_ = -1.0;
};

/// One trip through the simulated ballbot: the first plan from rest at start_m, then the navigator
/// and the simulation step by step until the goal is reached, the robot falls or gives up.
[[nodiscard]] TripResult run_trip(const NavigationWorld& world, const std::array<double, 2>& start_m,
                                  const std::array<double, 2>& goal_m, const TripOptions& options);

}  // namespace flatnav
