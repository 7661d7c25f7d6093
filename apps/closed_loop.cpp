#include "closed_loop.hpp"

#include <chrono>
#include <cmath>
#include <limits>
#include <random>

#include "flatnav/maps/collision.hpp"
#include "flatnav/planner/replan.hpp"
#include "flatnav/primitives/keyframe.hpp"
#include "flatnav/primitives/planar_extrema.hpp"
#include "flatnav/primitives/time_scaling.hpp"
#include "flatnav/sim/recovery.hpp"
#include "flatnav/sim/reference.hpp"

namespace flatnav::apps {
namespace {

using Clock = std::chrono::steady_clock;
constexpr double kCommandMargin_rad = 0.0175;  // the outer loop may ask a degree past the limit to correct errors
constexpr double kSettle_s = 0.5;              // after a stop, before planning again ...
constexpr double kSettledSpeed_mps = 0.05;     // ... once this slow,
constexpr double kMaxSettle_s = 3.0;           // or this long after the stop
constexpr double kMinReplanGap_s = 0.3;
constexpr double kEmergencyMargin_rad = 0.026;  // 1.5 degrees: the balancer overshoots an emergency stop by about that

/// What emergency stops and rejoins are planned to: under the emergency limit by the tracking overshoot,
/// so the executed lean stays within it.
double emergency_plan_limit(const RobotModel& robot) {
  return std::max(robot.lean_limit_rad, robot.emergency_lean_limit_rad - kEmergencyMargin_rad);
}

double ms_since(Clock::time_point begin) {
  return std::chrono::duration<double, std::milli>(Clock::now() - begin).count();
}

/// Off the plan: too far, or too fast and already drifting (the controller lags a fast lean-limited
/// segment by a few tenths of a m/s while staying within centimetres: that alone is not a push).
bool disturbed(const std::array<AxisState, 2>& ref, const Measured& m, const TripOptions& o) {
  const double position = std::hypot(ref[0].x_m - m.x.x_m, ref[1].x_m - m.y.x_m);
  const double velocity = std::hypot(ref[0].v_mps - m.x.v_mps, ref[1].v_mps - m.y.v_mps);
  return position > o.replan_position_error_m ||
         (velocity > o.replan_velocity_error_mps && position > o.replan_drift_m) ||
         std::hypot(ref[0].lean_rad - m.x.lean_rad, ref[1].lean_rad - m.y.lean_rad) > o.replan_lean_error_rad;
}

/// The stop from the measured state that clears the map: at the normal lean limit, else at the
/// emergency one (shorter), else swerving to a point beside the straight stop; when none clears, the
/// straight stop; when not even the emergency limit holds, the fixed-duration stop leaning least.
StoppingTrajectory checked_stop(const NavigationWorld& w, const Measured& m, double t_s) {
  const RobotModel& robot = w.robot();
  const FlatConstants& k = w.constants();
  auto clear = [&](const PlanarSegment& segment) {
    return check_collision(w.field(), Chain{{segment}, t_s}, k, w.planning_radius_m()).collision_free;
  };
  const StoppingTrajectory normal = stopping_trajectory(k, m.x, m.y, robot.lean_limit_rad, emergency_plan_limit(robot));
  if (normal.status == SolveStatus::kOk && clear(normal.segment)) return normal;
  StoppingTrajectory straight = normal;
  if (!normal.emergency) {
    StoppingTrajectory emergency =
        stopping_trajectory(k, m.x, m.y, emergency_plan_limit(robot), emergency_plan_limit(robot));
    emergency.emergency = true;
    if (emergency.status == SolveStatus::kOk && clear(emergency.segment)) return emergency;
    if (emergency.status == SolveStatus::kOk) straight = emergency;
  }
  // Straight ahead hits something: swerve, stopping at a point beside the straight stop's end.
  if (straight.status == SolveStatus::kOk) {
    const double end = straight.segment.duration_s();
    const AxisState ex = from_flat(k, straight.segment.x.jet(end)), ey = from_flat(k, straight.segment.y.jet(end));
    const Keyframe from = keyframe_at_state(0.0, m.x, m.y);
    for (double ring_m : {0.4, 0.8}) {
      StoppingTrajectory best;
      for (int i = 0; i < 8; ++i) {
        const double a = M_PI / 4 * i;
        const Keyframe to = keyframe_at_state(0.0, {ex.x_m + ring_m * std::cos(a), 0, 0, 0, 0}, {ey.x_m + ring_m * std::sin(a), 0, 0, 0, 0});
        const StretchResult r = stretch_to_lean_limit(k, planar_problem(from, to), end, emergency_plan_limit(robot));
        if (r.status != SolveStatus::kOk || !clear(r.segment)) continue;
        if (best.status != SolveStatus::kOk || r.segment.duration_s() < best.segment.duration_s()) {
          best = {SolveStatus::kOk, r.segment, emergency_plan_limit(robot), true};
        }
      }
      if (best.status == SolveStatus::kOk) return best;
    }
    return straight;  // nothing clear: the straight stop, the shortest
  }
  // Not even the emergency limit can be met (a violent push: the lean is already running away). Best
  // effort: of a few fixed durations, the stop with the least lean.
  StoppingTrajectory best;
  double best_lean = 1e300;
  for (double duration_s : {1.0, 1.5, 2.0, 3.0, 4.0}) {
    StoppingTrajectory s = stopping_trajectory(k, m.x, m.y, emergency_plan_limit(robot),
                                               emergency_plan_limit(robot), duration_s);
    if (s.status != SolveStatus::kOk) continue;
    const double lean = max_combined_lean_rad(s.segment, k.gravity_mps2) + (clear(s.segment) ? 0.0 : 10.0);
    if (lean < best_lean) best_lean = lean, best = s, best.emergency = true;
  }
  return best;
}

/// The planner of `flatnav plan` with the loop's options: the lattice, or the footprint's grid path
/// where the lattice cannot thread a passage in time; the same for the first plan and after a stop.
PlanResult plan_from(const NavigationWorld& w, const AxisState& x, const AxisState& y, const std::array<double, 2>& goal,
                     const TripOptions& o) {
  return plan_on_lattice(w.constants(), w.planning_map(), w.library(), x, y, goal, o.planner);
}

}  // namespace

NavigationWorld::NavigationWorld(const RobotModel& robot, OccupancyGrid grid, PrimitiveLibrary library,
                                 double tracking_margin_m)
    : robot_(robot), k_(flat_constants(robot)), grid_(std::move(grid)), library_(std::move(library)),
      tracking_margin_m_(tracking_margin_m) {
  const auto begin = Clock::now();
  field_ = std::make_unique<ClearanceField>(grid_);
  planning_ = std::make_unique<PlanningMap>(*field_, planning_radius_m());
  setup_ms_ = ms_since(begin);
}

std::vector<TripSpec> random_trips(const NavigationWorld& world, int count, unsigned seed, const CampaignOptions& o) {
  std::mt19937 rng(seed);
  const OccupancyGrid& g = world.grid();
  std::uniform_real_distribution<double> ux(g.origin_x_m, g.origin_x_m + g.width * g.resolution_m);
  std::uniform_real_distribution<double> uy(g.origin_y_m, g.origin_y_m + g.height * g.resolution_m);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const double radius = world.planning_radius_m() + o.min_clearance_m;
  auto random_free = [&] {
    for (;;) {
      const std::array<double, 2> p{ux(rng), uy(rng)};
      if (world.field().footprint_free(p[0], p[1], radius) && world.planning_map().component(p[0], p[1]) != 0) return p;
    }
  };
  std::vector<TripSpec> trips;
  for (int attempts = 0; static_cast<int>(trips.size()) < count && attempts < 1000 * count; ++attempts) {
    TripSpec trip{random_free(), random_free(), {}};
    const double d = std::hypot(trip.goal_m[0] - trip.start_m[0], trip.goal_m[1] - trip.start_m[1]);
    if (d < o.min_distance_m || d > o.max_distance_m) continue;
    if (world.planning_map().component(trip.start_m[0], trip.start_m[1]) !=
        world.planning_map().component(trip.goal_m[0], trip.goal_m[1])) continue;
    for (double p = o.push_probability; unit(rng) < p; p *= o.push_probability) {
      const double speed = 0.2 + (o.max_push_mps - 0.2) * unit(rng), heading = 2.0 * M_PI * unit(rng);
      trip.pushes.push_back({o.first_push_s + (o.push_window_s - o.first_push_s) * unit(rng), speed * std::cos(heading),
                             speed * std::sin(heading)});
    }
    trips.push_back(std::move(trip));
  }
  return trips;
}

double min_footprint_clearance_m(const ClearanceField& field, const std::vector<LogRow>& log, double footprint_radius_m) {
  double least = std::numeric_limits<double>::infinity();
  // Exact near contact: a touch is a touch, not a cell's worth of doubt.
  for (const LogRow& row : log) least = std::min(least, field.clearance_m(row.x.x_m, row.y.x_m, footprint_radius_m + 1.0));
  return least - footprint_radius_m;
}

Response respond_to_disturbance(const NavigationWorld& world, const Chain& plan, double t_s, const Measured& m) {
  const auto begin = Clock::now();
  const RobotModel& robot = world.robot();
  Response out;
  out.replan = {t_s, {m.x.x_m, m.y.x_m}};
  RejoinOptions rejoin_options;
  rejoin_options.emergency_lean_limit_rad = emergency_plan_limit(robot);
  const Rejoin rejoin = rejoin_plan(world.constants(), world.field(), world.planning_radius_m(), plan, t_s, m.x, m.y,
                                    {robot.lean_limit_rad, robot.speed_limit_mps}, rejoin_options);
  if (rejoin.ok) {
    out.plan = rejoin.chain;
    out.replan.emergency = rejoin.emergency;
  } else {
    const StoppingTrajectory stop = checked_stop(world, m, t_s);
    out.replan.kind = ReplanKind::kStop;
    out.replan.ok = stop.status == SolveStatus::kOk;
    out.replan.emergency = stop.emergency;
    if (out.replan.ok) out.plan = Chain{{stop.segment}, t_s};
  }
  out.replan.time_ms = ms_since(begin);
  return out;
}

TripResult run_trip(const NavigationWorld& world, const std::array<double, 2>& start_m,
                    const std::array<double, 2>& goal_m, const TripOptions& options) {
  const RobotModel& robot = world.robot();
  const FlatConstants& k = world.constants();
  TripResult trip;
  const AxisState rest_x{start_m[0], 0, 0, 0, 0}, rest_y{start_m[1], 0, 0, 0, 0};
  const PlanResult first = plan_from(world, rest_x, rest_y, goal_m, options);
  trip.plan_status = first.status;
  trip.first_plan_ms = trip.planning_time_ms = first.planning_time_ms;
  if (first.status != PlanStatus::kOk) return trip;
  trip.first_plan = first.chain;

  SimulationOptions sim_options;
  sim_options.controller = options.controller;
  sim_options.pushes = options.pushes;
  sim_options.seed = options.seed;
  sim_options.imu_noise_rad = options.imu_noise_rad;
  Simulation sim(robot, {rest_x, rest_y}, 0.0, sim_options);

  Chain plan = first.chain;
  Reference reference = Reference::from_chain(plan, k);
  bool stopping = false;
  double last_replan_s = -1e9;
  double emergency_until_s = -1.0;  // a rejoin at the emergency lean limit: until its segment ends
  const double normal_limit = robot.lean_limit_rad + kCommandMargin_rad;
  // Given up when the robot is still not there overtime_s after its latest plan should have ended.
  while (!sim.fell() && sim.time_s() < plan.start_time_s + plan.duration_s() + options.overtime_s) {
    const double t = sim.time_s();
    const Measured& m = sim.measured();
    if (!stopping && t - last_replan_s > kMinReplanGap_s && disturbed(reference.at(t), m, options)) {
      const Response response = respond_to_disturbance(world, plan, t, m);
      trip.replans.push_back(response.replan);
      trip.planning_time_ms += response.replan.time_ms;
      if (response.replan.ok) {
        plan = response.plan;
        reference = Reference::from_chain(plan, k);
        stopping = response.replan.kind == ReplanKind::kStop;
        emergency_until_s = !response.replan.emergency ? -1.0
                            : stopping                 ? 1e300
                                                       : t + plan.segments.front().duration_s();
      }
      last_replan_s = t;
    }
    const double plan_end_s = plan.start_time_s + plan.duration_s();
    const bool settled = std::hypot(m.x.v_mps, m.y.v_mps) < kSettledSpeed_mps || t > plan_end_s + kMaxSettle_s;
    if (stopping && t > plan_end_s + kSettle_s && settled) {
      // Stopped and settled: search again from rest where it stands (the balancer absorbs the last
      // mm/s). The simulation waits for the search, as the robot would, standing.
      const AxisState here_x{m.x.x_m, 0, 0, 0, 0}, here_y{m.y.x_m, 0, 0, 0, 0};
      const PlanResult again = plan_from(world, here_x, here_y, goal_m, options);
      trip.planning_time_ms += again.planning_time_ms;
      trip.replans.push_back({t, {m.x.x_m, m.y.x_m}, ReplanKind::kSearch, false, again.status == PlanStatus::kOk,
                              again.planning_time_ms});
      if (again.status != PlanStatus::kOk) break;  // nowhere to go: not reached
      plan = again.chain;
      plan.start_time_s = t;
      reference = Reference::from_chain(plan, k);
      stopping = false;
      emergency_until_s = -1.0;
      last_replan_s = t;
    }
    const double lean_limit = t < emergency_until_s ? robot.emergency_lean_limit_rad : normal_limit;
    sim.step(reference.at(t), lean_limit, stopping);
    const auto now = sim.true_state();
    if (!stopping && t > plan.start_time_s + plan.duration_s() &&
        std::hypot(now[0].x_m - goal_m[0], now[1].x_m - goal_m[1]) < options.goal_tolerance_m &&
        std::hypot(now[0].v_mps, now[1].v_mps) < kSettledSpeed_mps) {
      trip.reached = true;
      break;
    }
  }
  trip.simulation = sim.result();
  trip.fell = sim.fell();
  trip.duration_s = sim.time_s();
  trip.final_error_m = std::hypot(rest_x.x_m - goal_m[0], rest_y.x_m - goal_m[1]);
  if (!trip.simulation.log.empty()) {
    const LogRow& last = trip.simulation.log.back();
    trip.final_error_m = std::hypot(last.x.x_m - goal_m[0], last.y.x_m - goal_m[1]);
  }
  trip.min_clearance_m = min_footprint_clearance_m(world.field(), trip.simulation.log, robot.footprint_radius_m);
  trip.collided = trip.min_clearance_m <= 0.0;
  return trip;
}

}  // namespace flatnav::apps
