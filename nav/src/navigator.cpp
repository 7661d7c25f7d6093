#include "flatnav/nav/navigator.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <optional>

#include "flatnav/maps/collision.hpp"
#include "flatnav/planner/replan.hpp"
#include "flatnav/primitives/lattice.hpp"
#include "flatnav/sim/reference.hpp"

namespace flatnav {
namespace {

using Clock = std::chrono::steady_clock;
constexpr double kSettle_s = 0.5;              // after a stop, before planning again ...
constexpr double kSettledSpeed_mps = 0.05;     // ... once this slow,
constexpr double kMaxSettle_s = 3.0;           // or this long after the stop
constexpr double kMinReplanGap_s = 0.3;
// Slower than this, a new goal is planned from rest where the robot stands (the balancer holds it).
constexpr double kMovingSpeed_mps = 0.05;

double ms_since(Clock::time_point begin) {
  return std::chrono::duration<double, std::milli>(Clock::now() - begin).count();
}

/// The planner of `flatnav plan` with the loop's options: the lattice, or the footprint's grid path
/// where the lattice cannot thread a passage in time.
PlanResult plan_from(const NavigationWorld& w, const PlanarState& start, const std::array<double, 2>& goal,
                     const PlannerOptions& options) {
  return plan_on_lattice(w.constants(), w.planning_map(), w.library(), start, goal, options);
}

/// A rest-to-rest step and where it ends.
struct Step {
  PlanarSegment segment;
  std::array<double, 2> end_m{};
};

/// A stop may end inside the tracking margin (the last resort only keeps the bare footprint clear),
/// where a search refuses the start, or in a pocket beside an obstacle where the footprint with its
/// margin fits but is cut off from the goal. A rest-to-rest step from there, at the normal limits, to
/// a point that keeps the margin and lies in the goal's component of the footprint grid: on the
/// nearest ring (0.05 to 0.4 m, 16 directions) that has one, the first whose step keeps the bare
/// footprint clear of the map.
std::optional<Step> step_out_of_margin(const NavigationWorld& w, const std::array<double, 2>& p,
                                       const std::array<double, 2>& goal_m) {
  const int goal_component = w.planning_map().component(goal_m[0], goal_m[1]);
  const FlatConstants& k = w.constants();
  const ChainLimits& limits = w.limits().normal;
  for (double ring_m : {0.05, 0.1, 0.15, 0.2, 0.3, 0.4}) {
    for (int i = 0; i < 16; ++i) {
      const std::array<double, 2> to{p[0] + ring_m * std::cos(M_PI / 8 * i), p[1] + ring_m * std::sin(M_PI / 8 * i)};
      if (!w.field().footprint_free(to[0], to[1], w.planning_radius_m())) continue;
      if (w.planning_map().component(to[0], to[1]) != goal_component) continue;
      const Regenerated step = shortest_primitive(k, at_rest(p), to, {0.0, 0.0}, limits.lean_limit_rad,
                                                  limits.speed_limit_mps, 1.0);
      if (step.status != SolveStatus::kOk) continue;
      if (check_collision(w.field(), Chain{{step.segment}, 0.0}, k, w.robot().footprint_radius_m()).collision_free) {
        return Step{step.segment, to};
      }
    }
  }
  return std::nullopt;
}

}  // namespace

NavigationWorld::NavigationWorld(const Robot& robot, OccupancyGrid grid, PrimitiveLibrary library,
                                 double tracking_margin_m)
    : robot_(robot), grid_(std::move(grid)), library_(std::move(library)),
      tracking_margin_m_(tracking_margin_m) {
  const auto begin = Clock::now();
  field_ = std::make_unique<ClearanceField>(grid_);
  planning_ = std::make_unique<PlanningMap>(*field_, planning_radius_m());
  setup_ms_ = ms_since(begin);
}

double min_footprint_clearance_m(const ClearanceField& field, const std::vector<LogRow>& log, double footprint_radius_m) {
  double least = std::numeric_limits<double>::infinity();
  // Exact near contact: a touch is a touch, not a cell's worth of doubt.
  for (const LogRow& row : log) least = std::min(least, field.clearance_m(row.x.x_m, row.y.x_m, footprint_radius_m + 1.0));
  return least - footprint_radius_m;
}

Response respond_to_disturbance(const NavigationWorld& world, const Chain& plan, double t_plan_s, const PlanarState& m,
                                 bool stopping) {
  const auto begin = Clock::now();
  Response out;
  out.replan = {t_plan_s, {m.x.x_m, m.y.x_m}};
  RejoinOptions rejoin_options;
  const Limits& limits = world.limits();
  rejoin_options.emergency_lean_limit_rad = limits.emergency_plan_lean_rad();
  // Rejoining a stop would drive back to where the first stop ended: stop again from here instead.
  const Rejoin rejoin = stopping ? Rejoin{}
                                 : rejoin_plan(world.constants(), world.planning_map(), plan, t_plan_s, m, limits.normal,
                                               rejoin_options);
  if (rejoin.status == PlanStatus::kOk) {
    out.plan = rejoin.chain;
    out.replan.emergency = rejoin.emergency;
  } else {
    const CheckedStop stop = map_checked_stop(world.constants(), world.planning_map(), m, limits.normal.lean_limit_rad,
                                              limits.emergency_plan_lean_rad(), world.robot().footprint_radius_m());
    out.replan.kind = ReplanKind::kStop;
    out.replan.status = stop.status == SolveStatus::kOk ? PlanStatus::kOk : PlanStatus::kNoSafeStop;
    out.replan.emergency = stop.emergency;
    if (out.replan.status == PlanStatus::kOk) {
      out.plan = stop.chain;
      out.plan.start_time_s = t_plan_s;
    }
  }
  out.replan.time_ms = ms_since(begin);
  return out;
}

Navigator::Navigator(const NavigationWorld& world, const std::array<double, 2>& goal_m, const NavigatorOptions& options)
    : world_(world), goal_m_(goal_m), options_(options), detector_(options.replan) {}

PlanResult Navigator::plan_from_rest(const std::array<double, 2>& position_m, double t_plan_s) {
  return search(position_m, t_plan_s, options_.planner.termination.max_expansions);
}

PlanResult Navigator::plan_from_state(const PlanarState& measured, double t_plan_s) {
  const std::array<double, 2> position_m{measured.x.x_m, measured.y.x_m};
  const double speed_mps = std::hypot(measured.x.v_mps, measured.y.v_mps);
  if (speed_mps < kMovingSpeed_mps) return plan_from_rest(position_m, t_plan_s);
  PlanResult moving = plan_from(world_, measured, goal_m_, options_.planner);
  if (moving.status != PlanStatus::kOk) {
    // From rest in what is left of the budget (a tenth of it at least): the answer keeps the budget.
    const double budget_ms = options_.planner.termination.time_budget_ms;
    const double left_ms = std::max(0.1 * budget_ms, budget_ms - moving.planning_time_ms);
    PlanResult from_rest = search(position_m, t_plan_s, options_.planner.termination.max_expansions, left_ms);
    from_rest.planning_time_ms += moving.planning_time_ms;
    return from_rest;
  }
  follow(moving.chain, t_plan_s);
  return moving;
}

void Navigator::follow(const Chain& plan, double t_plan_s) {
  plan_ = plan;
  plan_.start_time_s = t_plan_s;
  reference_ = Reference::from_chain(plan_, world_.constants());
  stopping_ = lost_ = false;
  emergency_until_s_ = -1.0;
}

PlanResult Navigator::search(const std::array<double, 2>& position_m, double t_plan_s, long max_expansions,
                             std::optional<double> time_budget_ms) {
  PlannerOptions planner = options_.planner;
  planner.termination.max_expansions = max_expansions;
  if (time_budget_ms) planner.termination.time_budget_ms = *time_budget_ms;
  PlanResult result = plan_from(world_, at_rest(position_m), goal_m_, planner);
  const bool cut_off = result.status == PlanStatus::kGoalUnreachable &&
                       world_.planning_map().component(goal_m_[0], goal_m_[1]) != 0;
  if (result.status == PlanStatus::kStartInCollision || cut_off) {
    // Stopped inside the tracking margin, or in a pocket of it: step out first, then plan from there.
    if (const std::optional<Step> step = step_out_of_margin(world_, position_m, goal_m_)) {
      PlanResult onward = plan_from(world_, at_rest(step->end_m), goal_m_, planner);
      onward.planning_time_ms += result.planning_time_ms;
      if (onward.status == PlanStatus::kOk) {
        onward.chain.segments.insert(onward.chain.segments.begin(), step->segment);
        onward.keyframes_m.insert(onward.keyframes_m.begin(), position_m);
        // The step runs inside the margin: the plan's clearance is the step's, for the planning footprint.
        const CollisionReport inside =
            check_collision(world_.field(), Chain{{step->segment}, 0.0}, world_.constants(), world_.planning_radius_m());
        onward.min_clearance_m = std::min(onward.min_clearance_m, inside.min_clearance_m);
      }
      result = std::move(onward);
    }
  }
  if (result.status == PlanStatus::kOk) follow(result.chain, t_plan_s);
  return result;
}

NavigatorStep Navigator::respond(double t_plan_s, const PlanarState& m) {
  NavigatorStep step;
  if (!reference_) return step;  // no plan yet: stand
  // Checked every step (the noise floor follows every step), acted on only kMinReplanGap_s apart.
  const bool disturbed = detector_.disturbed(reference_->at(t_plan_s), m, t_plan_s);
  if (t_plan_s - last_replan_s_ > kMinReplanGap_s && disturbed) {
    const Response response = respond_to_disturbance(world_, plan_, t_plan_s, m, stopping_);
    step.replan = response.replan;
    if (response.replan.status == PlanStatus::kOk) {
      plan_ = response.plan;
      reference_ = Reference::from_chain(plan_, world_.constants());
      // Pushed again while stopping, the answer is a new stop; the first stop's lean limit still holds.
      const bool was_stopping = stopping_;
      stopping_ = response.replan.kind == ReplanKind::kStop;
      const double emergency_until_s = !response.replan.emergency ? -1.0
                                       : stopping_                ? std::numeric_limits<double>::infinity()
                                                                  : t_plan_s + plan_.segments.front().duration_s();
      emergency_until_s_ = was_stopping ? std::max(emergency_until_s_, emergency_until_s) : emergency_until_s;
    }
    last_replan_s_ = t_plan_s;
  }
  const double plan_end_s = plan_.start_time_s + plan_.duration_s();
  const bool settled = std::hypot(m.x.v_mps, m.y.v_mps) < kSettledSpeed_mps || t_plan_s > plan_end_s + kMaxSettle_s;
  if (stopping_ && t_plan_s > plan_end_s + kSettle_s && settled && t_plan_s >= next_search_s_) {
    // Stopped and settled: search again from rest where it stands (the balancer absorbs the last
    // mm/s). The robot waits for the search, standing; the lattice is capped lower than for a
    // first plan, so the grid path's keyframes come sooner.
    const long cap = std::min(options_.planner.termination.max_expansions, options_.replan_max_expansions);
    const PlanResult again = search({m.x.x_m, m.y.x_m}, t_plan_s, cap);
    step.replan = Replan{t_plan_s, {m.x.x_m, m.y.x_m}, ReplanKind::kSearch, false, again.status,
                         again.planning_time_ms};
    if (again.status != PlanStatus::kOk) {
      lost_ = true;  // nowhere to go from here: stand on the stop's end, and try again later
      next_search_s_ = t_plan_s + options_.retry_search_s;
    }
    last_replan_s_ = t_plan_s;
  }
  step.reference = reference_->at(t_plan_s);
  step.lean_command_limit_rad =
      t_plan_s < emergency_until_s_ ? world_.limits().recovery_command_lean_rad() : world_.limits().command_lean_rad();
  step.stopping = stopping_;
  step.tracking = true;
  return step;
}

bool Navigator::arrived(double t_plan_s, const PlanarState& state) const {
  return reference_ && !stopping_ && t_plan_s > plan_.start_time_s + plan_.duration_s() &&
         std::hypot(state.x.x_m - goal_m_[0], state.y.x_m - goal_m_[1]) < options_.goal_tolerance_m &&
         std::hypot(state.x.v_mps, state.y.v_mps) < kSettledSpeed_mps;
}

double Navigator::give_up_time_s() const { return plan_.start_time_s + plan_.duration_s() + options_.overtime_s; }

TripResult run_trip(const NavigationWorld& world, const std::array<double, 2>& start_m,
                    const std::array<double, 2>& goal_m, const TripOptions& options) {
  TripResult trip;
  Navigator navigator(world, goal_m, options.navigation);
  const PlanResult first = navigator.plan_from_rest(start_m, 0.0);
  trip.plan_status = first.status;
  trip.first_plan_ms = trip.planning_time_ms = first.planning_time_ms;
  if (first.status != PlanStatus::kOk) return trip;
  trip.first_plan = first.chain;

  SimulationOptions sim_options;
  sim_options.controller = options.controller;
  sim_options.pushes = options.pushes;
  sim_options.seed = options.seed;
  sim_options.imu_noise_rad = options.imu_noise_rad;
  Simulation sim(world.robot(), {AxisState{start_m[0], 0, 0, 0, 0}, AxisState{start_m[1], 0, 0, 0, 0}}, 0.0, sim_options);
  // Given up when the robot is still not there overtime_s after its latest plan should have ended.
  while (!sim.fell() && sim.time_s() < std::min(navigator.give_up_time_s(), options.max_duration_s)) {
    const double t_plan_s = sim.time_s();
    const NavigatorStep step = navigator.respond(t_plan_s, sim.measured());
    if (step.replan) {
      trip.replans.push_back(*step.replan);
      trip.replan_plans.push_back(navigator.plan());
      trip.planning_time_ms += step.replan->time_ms;
    }
    if (navigator.lost()) break;  // nowhere to go: not reached
    sim.step(step.reference, step.lean_command_limit_rad, step.stopping);
    if (navigator.arrived(t_plan_s, sim.true_state())) {
      trip.reached = true;
      break;
    }
  }
  trip.simulation = sim.result();
  trip.fell = sim.fell();
  trip.duration_s = sim.time_s();
  trip.final_error_m = std::hypot(start_m[0] - goal_m[0], start_m[1] - goal_m[1]);
  if (!trip.simulation.log.empty()) {
    const LogRow& last = trip.simulation.log.back();
    trip.final_error_m = std::hypot(last.x.x_m - goal_m[0], last.y.x_m - goal_m[1]);
  }
  trip.min_clearance_m = min_footprint_clearance_m(world.field(), trip.simulation.log, world.robot().footprint_radius_m());
  trip.collided = trip.min_clearance_m <= 0.0;
  return trip;
}

}  // namespace flatnav
