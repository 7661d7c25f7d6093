#pragma once
// Trips: the navigator driven through the simulated ballbot in lockstep, from a plan from rest to
// arrival (or a fall, or giving up), as `flatnav run`, `flatnav campaign`, the closed-loop tests and
// the benchmarks run it; and seeded random trips for campaigns (random_trips.hpp).

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "flatnav/nav/navigator.hpp"
#include "flatnav/sim/simulator.hpp"

namespace flatnav {

/// The least footprint clearance over a simulation log, by the clearance field (<= 0: contact).
[[nodiscard]] double min_footprint_clearance_m(const ClearanceField& field, const std::vector<LogRow>& log,
                                               double footprint_radius_m);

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
  /// The planning worker to use (its searcher for this world); none: the trip makes its own. A
  /// campaign reuses one per world and thread: its workspaces are built once.
  std::shared_ptr<PlanningWorker> worker;
};

/// How a trip ended.
enum class TripOutcome {
  kReached,  ///< The robot came to rest at the goal.
  kNoPlan,   ///< The first plan failed (TripResult::plan_status says why): the robot never moved.
  kFell,     ///< The simulated robot fell (or its state stopped being finite).
  kLost,     ///< The navigator found no plan to the goal from where the robot stood.
  kGaveUp,   ///< Not at the goal when the latest plan, and its overtime, had ended (or at max_duration_s).
};

/// "reached", "no plan", "fell", "lost", "gave up".
[[nodiscard]] const char* to_string(TripOutcome outcome);

struct TripResult {
  PlanStatus plan_status = PlanStatus::kOk;  ///< Of the first plan; the trip ran only when kOk.
  TripOutcome outcome = TripOutcome::kNoPlan;
  double duration_s = 0.0;  ///< Simulated time until reached (or given up).
  double final_error_m = 0.0;
  double min_clearance_m = 0.0;   ///< Of the executed footprint, by the clearance field.
  double planning_time_ms = 0.0;  ///< First plan plus every re-plan.
  double first_plan_ms = 0.0;
  std::vector<Replan> replans;
  Chain first_plan;
  std::vector<Chain> replan_plans;  ///< The plan followed after replans[i] (the old one when it failed).
  /// Times the robot came to rest on a stopping trajectory (where no moving plan was found), and why
  /// not: the moving search's status (its to_string), or "late" when its answer missed its hand-over.
  std::vector<std::string> stop_reasons;
  StepTimes control_step;       ///< The navigator's respond, per control step (waits for searches left out).
  SimulationResult simulation;  ///< The log at the control rate.

  [[nodiscard]] bool reached() const { return outcome == TripOutcome::kReached; }
  [[nodiscard]] bool fell() const { return outcome == TripOutcome::kFell; }
  /// The executed footprint touched an obstacle (whatever the outcome: a robot may touch and arrive).
  [[nodiscard]] bool collided() const { return !simulation.log.empty() && min_clearance_m <= 0.0; }
};

/// One trip through the simulated ballbot: the first plan from rest at start_m, then the navigator
/// and the simulation step by step until the goal is reached, the robot falls or gives up.
[[nodiscard]] TripResult run_trip(const NavigationWorld& world, const std::array<double, 2>& start_m,
                                  const std::array<double, 2>& goal_m, const TripOptions& options);

}  // namespace flatnav
