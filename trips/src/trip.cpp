#include "flatnav/trips/trip.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <string_view>

namespace flatnav {
namespace {

double ms_since(std::chrono::steady_clock::time_point begin) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - begin).count();
}

}  // namespace

const char* to_string(TripOutcome outcome) {
  switch (outcome) {
    case TripOutcome::kReached: return "reached";
    case TripOutcome::kNoPlan: return "no plan";
    case TripOutcome::kFell: return "fell";
    case TripOutcome::kLost: return "lost";
    case TripOutcome::kGaveUp: return "gave up";
  }
  return "unknown";
}

double min_footprint_clearance_m(const ClearanceField& field, const std::vector<LogRow>& log,
                                 double footprint_radius_m) {
  double least = std::numeric_limits<double>::infinity();
  // Exact near contact: a touch is a touch, not a cell's worth of doubt.
  for (const LogRow& row : log)
    least = std::min(least, field.clearance_m(row.x.x_m, row.y.x_m, footprint_radius_m + 1.0));
  return least - footprint_radius_m;
}

TripResult run_trip(const NavigationWorld& world, const std::array<double, 2>& start_m,
                    const std::array<double, 2>& goal_m, const TripOptions& options) {
  TripResult trip;
  NavigatorOptions navigation = options.navigation;
  navigation.lockstep = true;  // the simulation's clock waits at a hand-over: the same trip on any machine
  Navigator navigator(world, goal_m, navigation, options.worker);
  const PlanResult first = navigator.plan_from_rest(start_m, 0.0);
  trip.plan_status = first.status;
  trip.outcome = TripOutcome::kNoPlan;
  trip.first_plan_ms = trip.planning_time_ms = first.planning_time_ms;
  if (first.status != PlanStatus::kOk) return trip;
  trip.first_plan = first.chain;

  SimulationOptions sim_options;
  sim_options.controller = options.controller;
  sim_options.pushes = options.pushes;
  sim_options.seed = options.seed;
  sim_options.imu_noise_rad = options.imu_noise_rad;
  Simulation sim(world.robot(), {AxisState{start_m[0], 0, 0, 0, 0}, AxisState{start_m[1], 0, 0, 0, 0}}, 0.0,
                 sim_options);
  const char* last_moving_failure = nullptr;  // why the latest moving search found no plan
  bool was_stopping = false, reached = false, lost = false;
  // Given up when the robot is still not there overtime_s after its latest plan should have ended.
  while (!sim.fell() && sim.time_s() < std::min(navigator.give_up_time_s(), options.max_duration_s)) {
    const double t_plan_s = sim.time_s();
    const auto begin = std::chrono::steady_clock::now();
    const NavigatorStep step = navigator.respond(t_plan_s, sim.measured());
    trip.control_step.add(1000.0 * (ms_since(begin) - step.waited_ms));
    if (step.replan) {
      const Replan& r = *step.replan;
      trip.replans.push_back(r);
      trip.replan_plans.push_back(navigator.plan());
      trip.planning_time_ms += r.time_ms;
      if (r.kind == ReplanKind::kSearch && !r.ok() && std::string_view(r.reason) == "moving") {
        last_moving_failure = r.status_text();
      }
      // A search from rest after a stop: the robot stood still first.
      if (r.kind == ReplanKind::kSearch && was_stopping && std::string_view(r.reason) != "moving") {
        trip.stop_reasons.push_back(last_moving_failure ? last_moving_failure : "no moving plan asked for");
      }
    }
    was_stopping = step.stopping;
    if (navigator.lost()) {  // nowhere to go
      lost = true;
      break;
    }
    sim.step(step.reference, step.lean_command_limit_rad, step.stopping);
    if (navigator.arrived(t_plan_s, sim.true_state())) {
      reached = true;
      break;
    }
  }
  trip.simulation = sim.result();
  trip.outcome = sim.fell() ? TripOutcome::kFell
                 : reached  ? TripOutcome::kReached
                 : lost     ? TripOutcome::kLost
                            : TripOutcome::kGaveUp;
  trip.duration_s = sim.time_s();
  trip.final_error_m = std::hypot(start_m[0] - goal_m[0], start_m[1] - goal_m[1]);
  if (!trip.simulation.log.empty()) {
    const LogRow& last = trip.simulation.log.back();
    trip.final_error_m = std::hypot(last.x.x_m - goal_m[0], last.y.x_m - goal_m[1]);
  }
  trip.min_clearance_m =
      min_footprint_clearance_m(world.field(), trip.simulation.log, world.robot().footprint_radius_m());
  return trip;
}

}  // namespace flatnav
