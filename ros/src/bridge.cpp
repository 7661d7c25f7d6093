// C++20: flatnav on one side, the C++17 bridge structs on the other.
#include "flatnav/ros/bridge.hpp"

#include <cmath>
#include <optional>
#include <stdexcept>
#include <string_view>

#include "bridge_detail.hpp"
#include "flatnav/io/input_error.hpp"
#include "flatnav/io/map_readers.hpp"
#include "flatnav/io/primitive_library_yaml.hpp"
#include "flatnav/io/robot_yaml.hpp"
#include "flatnav/io/rosbag.hpp"
#include "flatnav/nav/navigator.hpp"
#include "flatnav/primitives/flat_map.hpp"
#include "flatnav/primitives/planar_frames.hpp"
#include "flatnav/primitives/trajectory_sampling.hpp"
#include "flatnav/sim/simulator.hpp"

namespace flatnav::ros_bridge {
namespace {

PlanarState to_state(const PlanarStateData& s) {
  return {AxisState{s.x_m, s.vx_mps, s.lean_x_rad, s.lean_rate_x_radps, 0.0},
          AxisState{s.y_m, s.vy_mps, s.lean_y_rad, s.lean_rate_y_radps, 0.0}};
}

PlanarStateData to_data(const PlanarState& s) {
  return {s.x.x_m, s.y.x_m, s.x.v_mps, s.y.v_mps, s.x.lean_rad, s.y.lean_rad, s.x.lean_rate_radps, s.y.lean_rate_radps};
}

TrajectoryPoint point_at(const FlatConstants& k, double t_s, const PlanarState& s) {
  TrajectoryPoint p;
  p.t_s = t_s;
  p.state = to_data(s);
  p.lean_accel_x_radps2 = s.x.lean_accel_radps2, p.lean_accel_y_radps2 = s.y.lean_accel_radps2;
  p.torque_x_nm = torque_nonlinear_nm(k, to_flat(k, s.x));
  p.torque_y_nm = torque_nonlinear_nm(k, to_flat(k, s.y));
  return p;
}

/// A goal's search that failed so that no later attempt to the same goal can succeed (unlike a
/// budget spent, which the navigator tries again from the plan's end).
bool no_plan_ever(PlanStatus status) {
  return status == PlanStatus::kGoalInCollision || status == PlanStatus::kGoalUnreachable ||
         status == PlanStatus::kInvalidProblem;
}

// Positions are taken only this far out, so that cell indices fit an int.
constexpr double kFar_m = 1e6;
constexpr double kFinestResolution_m = 1e-4;

/// The occupancy of a message cell, with map_server's trinary thresholds (as the YAML reader uses).
Cell classify(std::int8_t value) {
  static const MapServerSpec defaults;
  if (value < 0 || value > 100) return Cell::kUnknown;
  const double p = value / 100.0;
  return p > defaults.occupied_thresh ? Cell::kOccupied : p < defaults.free_thresh ? Cell::kFree : Cell::kUnknown;
}

}  // namespace

std::optional<std::string> detail::to_grid(const GridData& g, OccupancyGrid& out) {
  if (g.width <= 0 || g.height <= 0) return "the map is empty";
  if (!(std::isfinite(g.resolution_m) && g.resolution_m > 0.0)) return "the map's resolution is not a positive number";
  if (!(std::abs(g.origin_x_m) < kFar_m && std::abs(g.origin_y_m) < kFar_m))
    return "the map's origin is not finite or too far out";
  if (!(g.resolution_m >= kFinestResolution_m)) return "the map's resolution is finer than 0.1 mm";
  if (double(g.width) * g.resolution_m > kFar_m || double(g.height) * g.resolution_m > kFar_m)
    return "the map is too large";
  if (const std::string why = grid_size_problem(g.width, g.height); !why.empty()) return "the map has " + why;
  if (g.data.size() != std::size_t(g.width) * std::size_t(g.height))
    return "the map's data does not have width x height cells";
  out.width = g.width, out.height = g.height, out.resolution_m = g.resolution_m;
  out.origin_x_m = g.origin_x_m, out.origin_y_m = g.origin_y_m;
  out.cells.resize(g.data.size());
  for (std::size_t i = 0; i < g.data.size(); ++i) out.cells[i] = classify(g.data[i]);
  return std::nullopt;
}

struct PlanCopy::Data {
  Chain chain;
  FlatConstants constants;
};

PlanCopy::PlanCopy() = default;
PlanCopy::~PlanCopy() = default;
PlanCopy::PlanCopy(const PlanCopy&) = default;
PlanCopy& PlanCopy::operator=(const PlanCopy&) = default;
bool PlanCopy::empty() const { return !data_ || data_->chain.segments.empty(); }

std::vector<TrajectoryPoint> PlanCopy::sample(double dt_s) const {
  std::vector<TrajectoryPoint> out;
  if (empty() || !(dt_s > 0.0)) return out;
  const FlatConstants& k = data_->constants;
  for (const TrajectorySample& s : sample_trajectory(k, data_->chain, dt_s)) {
    TrajectoryPoint p = point_at(k, s.t_s, {s.x, s.y});
    p.torque_x_nm = s.torque_x_nm, p.torque_y_nm = s.torque_y_nm;
    out.push_back(p);
  }
  return out;
}

struct PreparedMap::Data {
  std::unique_ptr<NavigationWorld> world;
  std::shared_ptr<PlanningWorker> worker;
};

struct Planner::Impl {
  Robot robot;
  PrimitiveLibrary library;
  LibraryTablesPtr tables;  // the library's, shared by the worker of every map
  NavigatorOptions options;
  double tracking_margin_m = 0.1;
  std::unique_ptr<NavigationWorld> world;
  std::shared_ptr<PlanningWorker> worker;  // per world, built with it (its tables take milliseconds)
  std::unique_ptr<Navigator> navigator;    // per world: a new goal is asked of the same one
  std::optional<std::array<double, 2>> goal;
  /// What the goal's search reports when its answer comes ("plan ok", or "plan ok (new map)"); empty
  /// when no goal's search is pending.
  std::string goal_event;
  std::optional<DisturbanceDetector> noise;  // the odometry's noise floor, kept from navigator to navigator
  bool hold_wakeups = false;                 // Planner::hold_wakeups
  std::shared_ptr<PlanningWorker> to_wake;   // asked for a search, and not woken yet

  /// Worlds and navigators no longer used, kept until a node lets them go outside its lock
  /// (Planner::take_retired): a navigator's destructor waits for its search.
  std::vector<std::unique_ptr<NavigationWorld>> retired_worlds;
  std::vector<std::shared_ptr<PlanningWorker>> retired_workers;
  std::vector<std::unique_ptr<Navigator>> retired_navigators;

  /// The world and worker of a grid (and its field, when one is given); else why not.
  std::string prepare(OccupancyGrid grid, std::optional<ClearanceField> field,
                      std::unique_ptr<PreparedMap::Data>& out) const {
    // A map the planner cannot span is refused here, and the old one kept.
    if (std::string why = extent_problem(grid, library.lattice.resolution_m); !why.empty()) return "the map " + why;
    out = std::make_unique<PreparedMap::Data>();
    out->world =
        field ? std::make_unique<NavigationWorld>(robot, std::move(grid), std::move(*field), library, tracking_margin_m)
              : std::make_unique<NavigationWorld>(robot, std::move(grid), library, tracking_margin_m);
    out->worker = make_planning_worker(*out->world, options.planner, tables);
    return {};
  }

  void drop_navigator() {
    if (navigator) noise = navigator->detector();
    if (navigator) retired_navigators.push_back(std::move(navigator));
    goal_event.clear();
  }

  /// Why the goal cannot have a plan at all, at once (empty: it may): in collision, or in no
  /// component of the footprint grid or another than the robot's (a robot inside the tracking
  /// margin is in none; its search steps out first).
  std::string at_once(const std::array<double, 2>& g, const PlanarStateData& measured) const {
    if (!world->field().footprint_free(g[0], g[1], world->planning_radius_m()))
      return std::string("no plan: ") + to_string(PlanStatus::kGoalInCollision);
    const int goal = world->planning_map().component(g[0], g[1]),
              robot = world->planning_map().component(measured.x_m, measured.y_m);
    if (goal == 0 || (robot != 0 && robot != goal))
      return std::string("no plan: ") + to_string(PlanStatus::kGoalUnreachable);
    return {};
  }

  void plan(const PlanarStateData& measured, double t_s, const char* event) {
    if (!navigator) {
      navigator = std::make_unique<Navigator>(*world, *goal, options, worker);
      // The same odometry: its noise floor carries on (a fresh one would take the first jitter for a push).
      if (noise) navigator->keep_noise_floor_of(*noise);
    }
    navigator->request_goal(*goal, to_state(measured), t_s,
                            hold_wakeups ? PlanningWorker::Wake::kLater : PlanningWorker::Wake::kNow);
    if (hold_wakeups) to_wake = worker;
    goal_event = event;
  }
};

Planner::Planner(const PlannerConfig& config) : impl_(std::make_unique<Impl>()) {
  try {
    impl_->robot = load_robot(config.robot_yaml);
    impl_->library = load_library(config.primitives_yaml, impl_->robot);
    impl_->tables = build_library_tables(impl_->robot.flat(), impl_->library);
  } catch (const InputError& e) {
    throw std::runtime_error(e.what());
  }
  if (!(std::isfinite(config.time_budget_ms) && config.time_budget_ms > 0.0))
    throw std::runtime_error("time_budget_ms must be a positive number");
  if (!(std::isfinite(config.tracking_margin_m) && config.tracking_margin_m >= 0.0))
    throw std::runtime_error("tracking_margin_m must be a number >= 0");
  if (!(std::isfinite(config.search_horizon_s) && config.search_horizon_s > 0.0))
    throw std::runtime_error("search_horizon_s must be a positive number");
  if (!(std::isfinite(config.moving_search_budget_ms) && config.moving_search_budget_ms > 0.0))
    throw std::runtime_error("moving_search_budget_ms must be a positive number");
  impl_->options.planner = closed_loop_planner_options(impl_->robot);
  impl_->options.termination.time_budget_ms = config.time_budget_ms;
  impl_->options.search_horizon_s = config.search_horizon_s;
  impl_->options.moving_search_budget_ms = config.moving_search_budget_ms;
  impl_->tracking_margin_m = config.tracking_margin_m;
}

Planner::~Planner() = default;

PreparedMap::PreparedMap() = default;
PreparedMap::~PreparedMap() = default;
PreparedMap::PreparedMap(PreparedMap&&) noexcept = default;
PreparedMap& PreparedMap::operator=(PreparedMap&&) noexcept = default;

PreparedMap Planner::prepare_map(const GridData& data) const {
  PreparedMap out;
  OccupancyGrid grid;
  if (const auto why = detail::to_grid(data, grid)) {
    out.problem_ = *why;
    return out;
  }
  out.problem_ = impl_->prepare(std::move(grid), std::nullopt, out.data_);
  return out;
}

PreparedMap Planner::prepare_map(ObstacleLayer& layer) const {
  PreparedMap out;
  ObstacleLayer::Impl& seen = *layer.impl_;
  if (!seen.layer) {
    out.problem_ = "the layer's static map was refused";
    return out;
  }
  if (seen.layer->has_changes()) seen.field->update(seen.layer->grid(), seen.layer->take_changes());
  out.problem_ = impl_->prepare(seen.layer->grid(), seen.field->copy(), out.data_);
  return out;
}

std::string Planner::set_map(const GridData& data, const PlanarStateData& measured, double t_s) {
  return use_map(prepare_map(data), measured, t_s);
}

std::string Planner::use_map(PreparedMap map, const PlanarStateData& measured, double t_s) {
  if (!map.problem().empty() || !map.data_) return map.problem().empty() ? "the map is not prepared" : map.problem();
  impl_->drop_navigator();  // it refers to the old world
  if (impl_->world) impl_->retired_worlds.push_back(std::move(impl_->world));
  if (impl_->worker) impl_->retired_workers.push_back(std::move(impl_->worker));
  impl_->world = std::move(map.data_->world);
  impl_->worker = std::move(map.data_->worker);
  if (!impl_->goal || !finite(measured)) return {};
  if (!impl_->at_once(*impl_->goal, measured).empty()) return {};  // no plan on this map: hold (has_plan() is false)
  impl_->plan(measured, t_s, "plan ok (new map)");
  return {};
}

std::string Planner::set_goal(double x_m, double y_m, const PlanarStateData& measured, double t_s) {
  if (!std::isfinite(x_m) || !std::isfinite(y_m)) return "the goal is not finite";
  if (!(std::abs(x_m) < kFar_m && std::abs(y_m) < kFar_m)) return "the goal is off the map";
  if (!impl_->world) return "no map yet";
  const CellIndex cell = impl_->world->grid().cell_of(x_m, y_m);
  if (!impl_->world->grid().contains(cell.ix, cell.iy)) return "the goal is off the map";
  if (!finite(measured)) return "the odometry is not finite";
  const std::array<double, 2> goal{x_m, y_m};
  if (std::string why = impl_->at_once(goal, measured); !why.empty()) {
    impl_->drop_navigator();
    impl_->goal.reset();
    return why;
  }
  impl_->goal = goal;
  impl_->plan(measured, t_s, "plan ok");
  return {};
}

ControlStep Planner::step(double t_s, const PlanarStateData& measured) {
  ControlStep out;
  Impl& m = *impl_;
  if (!m.navigator || !finite(measured) || !std::isfinite(t_s)) return out;
  const NavigatorStep s = m.navigator->respond(t_s, to_state(measured));
  out.tracking = s.tracking;
  out.stopping = s.stopping;
  out.lean_command_limit_rad = s.lean_command_limit_rad;
  out.reference = point_at(m.world->constants(), t_s, s.reference);
  if (s.replan) {
    const Replan& r = *s.replan;
    const bool ok = r.ok();
    const bool goal_answer =
        !m.goal_event.empty() && r.kind == ReplanKind::kSearch && !r.late && std::string_view(r.reason) == "new goal";
    out.new_plan = ok;
    out.event_ms = r.time_ms;
    if (goal_answer && ok) {
      out.event = m.goal_event;
      m.goal_event.clear();
    } else if (goal_answer && !s.tracking) {
      out.event = std::string("no plan: ") + r.status_text();  // the goal's plan, and none to follow
      out.dropped_plan = true;
      m.drop_navigator();
      m.goal.reset();
      return out;
    } else if (goal_answer && no_plan_ever(r.search_status)) {
      // Rejected for good while a plan is followed: forgotten (a new map does not bring it back);
      // the robot finishes what it follows and stands at its end.
      out.event = std::string("goal rejected: no plan: ") + r.status_text();
      m.navigator->cancel_goal(to_state(measured));
      m.goal.reset();
      m.goal_event.clear();
    } else {
      out.event = std::string(to_string(r.kind)) + " " + r.status_text();
    }
  }
  if (out.new_plan) out.plan = current_plan();
  out.arrived = m.navigator->arrived(t_s, to_state(measured));
  return out;
}

bool Planner::plan_blocked(const PlanCopy& copy, const PreparedMap& map, double t_s) {
  if (copy.empty() || !map.data_ || !map.data_->world) return false;
  const NavigationWorld& world = *map.data_->world;
  const Chain& plan = copy.data_->chain;
  double start_s = plan.start_time_s;
  for (const PlanarSegment& segment : plan.segments) {
    const double end_s = start_s + segment.duration_s();
    if (end_s >= t_s && !collision_free(world.constants(), world.planning_map(), segment)) return true;
    start_s = end_s;
  }
  return false;
}

std::string Planner::stop(double t_s, const PlanarStateData& measured) {
  Impl& m = *impl_;
  m.goal.reset();
  m.goal_event.clear();
  if (!m.navigator) return {};  // nothing followed: the robot holds where it is
  if (!finite(measured) || !std::isfinite(t_s)) return "the odometry is not finite";
  const RecoveryStatus status = m.navigator->stop(t_s, to_state(measured));
  if (status != RecoveryStatus::kOk) return std::string("no stop: ") + to_string(status);
  return {};
}

struct Retired::Data {  // destroyed from the bottom up: navigators, then their workers, then the worlds
  std::vector<std::unique_ptr<NavigationWorld>> worlds;
  std::vector<std::shared_ptr<PlanningWorker>> workers;
  std::vector<std::unique_ptr<Navigator>> navigators;
};

Retired::Retired() = default;
Retired::~Retired() = default;
Retired::Retired(Retired&&) noexcept = default;
Retired& Retired::operator=(Retired&&) noexcept = default;

void Planner::hold_wakeups() { impl_->hold_wakeups = true; }

std::function<void()> Planner::take_wakeup() {
  if (!impl_->to_wake) return {};
  return [worker = std::move(impl_->to_wake)] { worker->wake(); };
}

Retired Planner::take_retired() {
  Retired out;
  if (impl_->retired_worlds.empty() && impl_->retired_workers.empty() && impl_->retired_navigators.empty()) return out;
  out.data_ = std::make_unique<Retired::Data>();
  out.data_->worlds.swap(impl_->retired_worlds);
  out.data_->workers.swap(impl_->retired_workers);
  out.data_->navigators.swap(impl_->retired_navigators);
  return out;
}

PlanCopy Planner::current_plan() const {
  PlanCopy copy;
  if (impl_->navigator)
    copy.data_ =
        std::make_shared<const PlanCopy::Data>(PlanCopy::Data{impl_->navigator->plan(), impl_->world->constants()});
  return copy;
}

bool Planner::goal(double& x_m, double& y_m) const {
  if (!impl_->goal) return false;
  x_m = (*impl_->goal)[0], y_m = (*impl_->goal)[1];
  return true;
}

bool Planner::has_plan() const { return impl_->navigator != nullptr; }
double Planner::control_period_s() const { return impl_->robot.control_period_s(); }
double Planner::lean_limit_rad() const { return impl_->robot.limits().normal.lean_limit_rad; }

struct Sim::Impl {
  Robot robot;
  std::optional<Simulation> sim;
  std::optional<Reference> reference;
  PlanarState hold{};
  double lean_command_limit_rad = 0.0;
  bool stopping = false;
};

Sim::Sim(const std::string& robot_yaml, double x_m, double y_m) : impl_(std::make_unique<Impl>()) {
  if (!std::isfinite(x_m) || !std::isfinite(y_m)) throw std::runtime_error("the start is not finite");
  try {
    impl_->robot = load_robot(robot_yaml);
  } catch (const InputError& e) {
    throw std::runtime_error(e.what());
  }
  impl_->hold = {AxisState{x_m, 0, 0, 0, 0}, AxisState{y_m, 0, 0, 0, 0}};
  impl_->sim.emplace(impl_->robot, impl_->hold, 0.0, SimulationOptions{});
  impl_->lean_command_limit_rad = impl_->robot.limits().command_lean_rad();
}

Sim::~Sim() = default;

void Sim::follow_limits(double lean_command_limit_rad, bool stopping) {
  if (std::isfinite(lean_command_limit_rad) && lean_command_limit_rad > 0.0)
    impl_->lean_command_limit_rad = lean_command_limit_rad;
  impl_->stopping = stopping;
}

void Sim::follow(std::vector<TrajectoryPoint> trajectory) {
  Impl& m = *impl_;
  if (trajectory.empty()) {
    const PlanarState now = m.sim->true_state();
    m.hold = {AxisState{now.x.x_m, 0, 0, 0, 0}, AxisState{now.y.x_m, 0, 0, 0, 0}};
    m.reference.reset();
    return;
  }
  std::vector<TrajectorySample> samples;
  samples.reserve(trajectory.size());
  for (const TrajectoryPoint& p : trajectory) {
    TrajectorySample s;
    s.t_s = p.t_s;
    const PlanarState st = to_state(p.state);
    s.x = st.x, s.y = st.y;
    s.x.lean_accel_radps2 = p.lean_accel_x_radps2, s.y.lean_accel_radps2 = p.lean_accel_y_radps2;
    s.torque_x_nm = p.torque_x_nm, s.torque_y_nm = p.torque_y_nm;
    samples.push_back(s);
  }
  m.reference = Reference::from_samples(std::move(samples));
}

void Sim::push(double vx_mps, double vy_mps) { impl_->sim->push_now(vx_mps, vy_mps); }

bool Sim::step() {
  Impl& m = *impl_;
  const PlanarState ref = m.reference ? m.reference->at(m.sim->time_s()) : m.hold;
  m.sim->step(ref, m.lean_command_limit_rad, m.stopping);
  return !m.sim->fell();
}

double Sim::time_s() const { return impl_->sim->time_s(); }
double Sim::control_period_s() const { return impl_->robot.control_period_s(); }
PlanarStateData Sim::state() const { return to_data(impl_->sim->measured()); }
bool Sim::fell() const { return impl_->sim->fell(); }

GridData read_map_yaml(const std::string& path) {
  OccupancyGrid grid;
  try {
    grid = read_map_server(path);
  } catch (const InputError& e) {
    throw std::runtime_error(e.what());
  }
  GridData out;
  out.width = grid.width, out.height = grid.height, out.resolution_m = grid.resolution_m;
  out.origin_x_m = grid.origin_x_m, out.origin_y_m = grid.origin_y_m;
  out.data.resize(grid.cells.size());
  for (std::size_t i = 0; i < grid.cells.size(); ++i) out.data[i] = io::ros_occupancy(grid.cells[i]);
  return out;
}

PlanarStateData in_parent_frame(const PlanarStateData& s, double x_m, double y_m, double yaw_rad) {
  return to_data(flatnav::in_parent_frame(to_state(s), {x_m, y_m, yaw_rad}));
}

double yaw_of_quaternion(double w, double x, double y, double z) { return flatnav::yaw_of_quaternion(w, x, y, z); }

std::array<double, 2> lean_of_quaternion(double w, double x, double y, double z) {
  const PlanarLean lean = flatnav::lean_of_quaternion(w, x, y, z);
  return {lean.x_rad, lean.y_rad};
}

std::array<double, 4> lean_quaternion_xyzw(double lean_x_rad, double lean_y_rad) {
  return flatnav::lean_quaternion_xyzw(lean_x_rad, lean_y_rad);
}

}  // namespace flatnav::ros_bridge
