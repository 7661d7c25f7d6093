#pragma once
// Navigation: a plan on a map, followed control step by control step, and answered when the robot
// is pushed or drifts. The control step does bounded work only: it samples the reference, checks
// for a disturbance and answers one within the step (a regenerated segment back onto the plan, or,
// when none fits, a stopping trajectory checked against the map), and hands searches to a worker
// thread. After a stop starts, a plan from the moving stop is searched at once and taken over at a
// control step boundary where the stop's reference meets its start, so the robot carries on; it
// stops and searches from rest only where no moving plan exists. The Navigator holds that policy;
// run_trip (flatnav/trips/trip.hpp) drives it through the simulated ballbot, as `flatnav run` and
// the campaign do; the ROS planner node drives it on the robot's clock.

#include <array>
#include <cmath>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "flatnav/control/disturbance.hpp"
#include "flatnav/control/reference.hpp"
#include "flatnav/maps/clearance.hpp"
#include "flatnav/maps/occupancy_grid.hpp"
#include "flatnav/nav/planning_worker.hpp"
#include "flatnav/planner/lattice_planner.hpp"
#include "flatnav/primitives/robot.hpp"

namespace flatnav {

/// What every trip on one map shares, built once: the map, its clearance field, the planning map
/// and the primitive library. Plans, rejoins and stops clear the footprint by a tracking margin
/// (the controller follows a plan within a few centimetres), like an inflation layer.
class NavigationWorld {
 public:
  NavigationWorld(const Robot& robot, OccupancyGrid grid, PrimitiveLibrary library, double tracking_margin_m = 0.1);
  /// The same, with the grid's clearance field already computed (say, kept up to date by
  /// ClearanceField::update as a sensor sees obstacles). Throws std::invalid_argument when the field
  /// is not the grid's size.
  NavigationWorld(const Robot& robot, OccupancyGrid grid, ClearanceField field, PrimitiveLibrary library,
                  double tracking_margin_m = 0.1);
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
  // The grid path keeps off walls too: hugging them, a sideways push beside a shelf can touch it.
  options.objective.grid_clearance_cost = true;
  // The weighted search without flatnav plan's goal slack and clearance-aware heuristic: which path
  // the search finds decides where the pushes land, and the full search's paths are the ones the
  // campaign's pushed trips are held to (tests/nav/test_closed_loop_trips.cpp, `flatnav campaign`).
  options.goal_slack_s = 0.0;
  options.clearance_aware_heuristic = false;
  // The chain through the search's keyframes only, as the search left them: the balancers follow its
  // gentler lean. flatnav plan's brisk ramps and divided intervals make trips shorter, but the
  // balancers then lean past the plan where it starts and stops by more than the campaign allows.
  options.keyframe_spacing_m = 0.0;
  // Its chains carry braking speed caps that a loose timing leaves slow: the optimizer polishes further.
  options.timing_tolerance = 1e-4;
  // The penalty timing stops short of the limits, and the recovery from pushes is tuned on the slack
  // it leaves: with the SQP's timing the campaign's trips take as long, but a few more pushed ones
  // track worse (pushed tracking error p99 3.7 to 5.5 cm over seeds 7-16).
  options.timing_method = TimingMethod::kPenalty;
  options.ramp_keyframes = false;
  options.pull_waypoints = false;
  return options;
}

/// The navigation policy's knobs.
struct NavigatorOptions {
  PlannerOptions planner = closed_loop_planner_options();
  /// The budget of a search from rest and the lattice cap of every search (navigator_termination);
  /// its stop_requested is not used: the worker cancels a search a newer request supersedes.
  Termination termination = navigator_termination();
  /// Searches from rest after a stop cap the lattice lower still: the grid path's keyframes come
  /// sooner. The first plan keeps termination.max_expansions: the lattice's paths keep off walls
  /// where the grid path's hug them.
  long replan_max_expansions = 1500;
  double goal_tolerance_m = 0.1;  ///< Reached: this close to the goal, and slower than 0.05 m/s.
  double overtime_s = 40.0;       ///< Given up this long after the latest plan should have ended.
  /// Tracking errors that trigger a re-plan. The velocity error counts at once, with no drift first
  /// (a push noticed a few steps late may have no clear stop left); its threshold rises above a noisy
  /// sensor's jitter (DisturbanceDetector).
  DisturbanceThresholds replan{.position_error_m = 0.15,
                               .velocity_error_mps = 0.2,
                               .drift_m = 0.0,
                               .lean_error_rad = 0.0524,
                               .velocity_noise_sigmas = 4.0};
  double retry_search_s = 1.0;  ///< After a search from rest found nothing, the next one waits this long.
  /// A search from a moving state (on a braking stop after a push, or to a new goal while driving)
  /// starts from the state the current reference will have this long after it is asked for, and the
  /// plan is adopted there, at the first control step at or after that time: the hand-over is
  /// continuous. Its budget is moving_search_budget_ms, which must end before that time.
  double search_horizon_s = 0.2;
  double moving_search_budget_ms = 150.0;
  /// The clock's kind. A real clock never waits: an answer late for its hand-over is dropped (the
  /// robot carries on with what it has). A lockstep simulation's clock stands still while it waits,
  /// at the hand-over, for an answer not there yet: trips are the same whatever the machine's load.
  bool lockstep = false;
};

/// How the loop answered: rejoined the plan (one regenerated segment), started a stopping trajectory
/// (when no rejoin fits), or adopted a searched plan (from the moving stop, or from rest after one).
enum class ReplanKind { kRejoin, kStop, kSearch };
[[nodiscard]] constexpr const char* to_string(ReplanKind kind) {
  return kind == ReplanKind::kRejoin ? "rejoin" : kind == ReplanKind::kStop ? "stop" : "search";
}

/// One re-plan: when, where, how, why, and its wall time.
struct Replan {
  double t_s = 0.0;
  std::array<double, 2> position_m{};
  ReplanKind kind = ReplanKind::kRejoin;
  bool emergency = false;                         ///< It needed the emergency lean limit.
  PlanStatus search_status = PlanStatus::kOk;     ///< kSearch: the search's status.
  RecoveryStatus recovery = RecoveryStatus::kOk;  ///< kRejoin, kStop: kNoSafeStop when not even a stop was found.
  double time_ms = 0.0;                           ///< The rejoin's or stop's own time; a search's on the worker.
  /// Why: what the tracking error was ("velocity error", "position error", "lean error") for a
  /// rejoin or stop; for a search, where it started from ("moving", "from rest", "new goal", "retry").
  const char* reason = "";
  bool late = false;  ///< A search whose answer came after its hand-over (dropped).

  /// The re-plan gave the robot a new reference.
  [[nodiscard]] bool ok() const {
    return kind == ReplanKind::kSearch ? search_status == PlanStatus::kOk && !late : recovery == RecoveryStatus::kOk;
  }
  /// "ok", "late", or the failing status's to_string.
  [[nodiscard]] const char* status_text() const {
    if (late) return "late";
    return kind == ReplanKind::kSearch ? to_string(search_status) : to_string(recovery);
  }
};

/// What the loop does the control step it notices a disturbance: rejoin the plan, else stop.
struct Response {
  Replan replan;  ///< kRejoin or kStop; recovery kNoSafeStop when not even a stop could be computed.
  Chain plan;     ///< The new reference from t_plan_s (the rejoined plan, or the stopping trajectory).
};

/// The response to a disturbance at t_plan_s, measured state m, while following `plan`; within one control
/// step (see bench_closed_loop). While `stopping` (`plan` is a stop) it is a new stop from m, never a
/// rejoin (that would drive back to the old stop's end).
[[nodiscard]] Response respond_to_disturbance(const NavigationWorld& world, const Chain& plan, double t_plan_s,
                                              const PlanarState& m, bool stopping = false);

/// What the navigator asks of the controller for one control step.
struct NavigatorStep {
  PlanarState reference{};  ///< The state to track now (valid when tracking).
  double lean_command_limit_rad =
      0.0;                       ///< The normal lean limit, or the recovery one (Limits::recovery_command_lean_rad).
  bool stopping = false;         ///< Following a stopping trajectory.
  bool tracking = false;         ///< False: no plan to follow (none yet, or lost).
  std::optional<Replan> replan;  ///< Set when this step re-planned (or a search it waited for ended).
  double waited_ms = 0.0;        ///< Lockstep only: how long this step waited for a search.
};

/// A worker with flatnav's own searcher for this world (WorldSearcher) and these planner options.
/// `tables`: the world's library's (build_library_tables), shared with workers of other worlds of
/// that library; null: the searcher builds its own.
[[nodiscard]] std::shared_ptr<PlanningWorker> make_planning_worker(const NavigationWorld& world,
                                                                   const PlannerOptions& options,
                                                                   LibraryTablesPtr tables = nullptr);

/// Owns the plan to a goal and answers each control step from the measured state with bounded work:
/// the reference and the lean command limit; on a disturbance, a rejoin or a map-checked stop (both
/// well inside a control step); and searches, which run on a PlanningWorker's thread. After a stop
/// starts, a search from the moving stop is asked for at once, from where the stop will be
/// options.search_horizon_s later, and adopted there: the robot carries on without standing still.
/// Only when no moving plan is found does the stop run to rest, and then a search from rest follows.
/// The control step never waits for a search (in lockstep mode it waits at a hand-over, as the
/// simulation's clock allows). Not thread-safe: one control thread drives it.
class Navigator {
 public:
  /// The world (and the worker, which may be shared by navigators on one thread, one at a time) must
  /// outlive the navigator. Without a worker it makes its own (make_planning_worker).
  Navigator(const NavigationWorld& world, const std::array<double, 2>& goal_m, const NavigatorOptions& options,
            std::shared_ptr<PlanningWorker> worker = nullptr);
  Navigator(NavigationWorld&&, const std::array<double, 2>&, const NavigatorOptions&,
            std::shared_ptr<PlanningWorker> = nullptr) = delete;

  /// Plans from rest at position_m, starting at t_plan_s, and waits for it (the first plan of a trip,
  /// the robot standing); the navigator follows it when ok. A start inside the tracking margin (but
  /// clear for the bare footprint) first steps out of it: the plan's first segment, kept clear of the
  /// map for the bare footprint, so min_clearance_m is then negative.
  PlanResult plan_from_rest(const std::array<double, 2>& position_m, double t_plan_s);
  /// Plans from the measured state at t_plan_s and waits for it: a moving state is connected straight
  /// into the lattice (braking first when it is past the limits), so the plan starts with the robot's
  /// own velocity and lean; when no plan leaves from it (or the robot is at rest), as plan_from_rest.
  PlanResult plan_from_state(const PlanarState& measured, double t_plan_s);
  /// A new goal, without waiting: the search runs on the worker. Following a plan, the new one starts
  /// from where the current reference will be options.search_horizon_s on, and takes over there;
  /// without one, from the measured state (at rest where slow), taken over when it is there.
  /// With Wake::kLater the worker sleeps until the caller wakes it (PlanningWorker::wake).
  void request_goal(const std::array<double, 2>& goal_m, const PlanarState& measured, double t_plan_s,
                    PlanningWorker::Wake wake = PlanningWorker::Wake::kNow);
  /// Forgets the goal (a goal the caller found to have no plan): no search for it stays pending, is
  /// retried or taken over, and none is asked for until the next request_goal. The robot follows
  /// what it has, the plan or a stop, to its end and stands there (arrived() there); without a plan,
  /// where it stands (`at`). A push still gets a rejoin or a stop.
  void cancel_goal(const PlanarState& at);
  /// Brakes to a stop from the measured state (a cancelled goal): the map-checked stop within the
  /// limits, followed from t_plan_s, and the goal forgotten as by cancel_goal. Not kOk: no stop could
  /// be computed, and the navigator goes on as it was.
  RecoveryStatus stop(double t_plan_s, const PlanarState& measured);
  /// The answer for the control step at t_plan_s.
  [[nodiscard]] NavigatorStep respond(double t_plan_s, const PlanarState& measured);
  /// At the goal, slow, past the plan's end, and no search pending (with the true or measured state at t_plan_s).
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
  /// A search asked of the worker and not answered yet.
  struct Pending {
    long id = 0;
    double adopt_at_s = 0.0;  ///< The hand-over: the first control step at or after it.
    bool moving = false;      ///< From a moving reference: only adopted at its hand-over, never late.
    const char* reason = "";
    int attempt = 1;  ///< Moving searches are asked for again when late, up to kMovingAttempts.
  };
  static constexpr int kMovingAttempts = 3;
  /// A moving search missed its hand-over: asked for again further on while the reference has room,
  /// else (a new goal) from rest where the current plan ends, or (a stop) not: the stop runs to rest.
  void retry_moving(double t_plan_s);
  /// Asks for a plan from rest where the current plan ends, taken over there.
  void request_from_plan_end(const char* reason);
  [[nodiscard]] double plan_end_s() const;
  /// Asks the worker for a plan from `start`, to be followed from adopt_at_s.
  void request(const PlanarState& start, double adopt_at_s, bool moving, bool from_rest, const char* reason,
               double budget_ms, long max_expansions, std::shared_ptr<const Chain> rejoin = nullptr,
               PlanningWorker::Wake wake = PlanningWorker::Wake::kNow);
  /// Takes a finished search in at its hand-over (the step's replan says so).
  void take_answer(double t_plan_s, NavigatorStep& step);
  /// On a disturbance: a rejoin, or a stop and a search from the moving stop.
  void answer_disturbance(double t_plan_s, const PlanarState& m, NavigatorStep& step);
  /// Waits for the search (a synchronous plan) and follows its plan when ok.
  PlanResult wait_and_follow(double t_plan_s);
  /// Makes `plan` (its reference built) the one followed, started at its own start_time_s.
  void follow(Chain plan, Reference reference);

  const NavigationWorld& world_;
  std::array<double, 2> goal_m_;
  NavigatorOptions options_;
  std::shared_ptr<PlanningWorker> worker_;
  DisturbanceDetector detector_;
  Chain plan_;
  std::shared_ptr<const Chain>
      goal_plan_;  // the latest plan to the goal (not a stop): a moving search rejoins it first
  std::optional<Reference> reference_;
  std::optional<Pending> pending_;
  std::optional<SearchAnswer> answer_;  // taken from the worker, waiting for its hand-over
  bool stopping_ = false, lost_ = false;
  double last_replan_s_ = -1e9;
  double next_search_s_ = -1e9;
  bool has_goal_ = true;  // false after cancel_goal or stop: no search until a new goal
  // Until when the lean command may use the recovery limit: a rejoin at the emergency lean limit until
  // its segment ends, an emergency stop until the next plan, a plan that brakes first until it has.
  double emergency_until_s_ = -1.0;
};

/// A driver's measure of the control step (the navigator's respond) over a run, in fixed memory
/// however long the run: a histogram of 0.1 us bins up to 100 us, 10 us bins up to 10 ms and 1 ms
/// bins up to 1 s. Percentiles are exact to their bin (read at its upper edge); the maximum is exact.
class StepTimes {
 public:
  void add(double us);
  [[nodiscard]] long count() const { return count_; }
  [[nodiscard]] double max_us() const { return max_us_; }
  /// The q-quantile (0..1), at its bin's upper edge (never above the maximum).
  [[nodiscard]] double percentile_us(double q) const;
  /// Adds another run's steps (a campaign's trips).
  void merge(const StepTimes& other);
  /// The histogram's non-empty bins as (bin, count), to write it out; add_bin() puts them back (with
  /// the maximum, add_max_us()) into an equal histogram.
  [[nodiscard]] std::vector<std::pair<int, std::uint32_t>> nonzero_bins() const;
  void add_bin(int bin, std::uint32_t count);
  void add_max_us(double us) { max_us_ = std::max(max_us_, us); }

 private:
  static constexpr int kFine = 1000, kMedium = 990, kCoarse = 990;  // 0-100 us, 100 us-10 ms, 10 ms-1 s
  static constexpr int kBins = kFine + kMedium + kCoarse + 1;       // and one for anything longer
  [[nodiscard]] static int bin_of(double us);
  [[nodiscard]] static double upper_edge_us(int bin);
  std::array<std::uint32_t, kBins> bins_{};
  long count_ = 0;
  double max_us_ = 0.0;
};

}  // namespace flatnav
