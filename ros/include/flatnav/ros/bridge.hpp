#pragma once
// The ROS nodes' view of flatnav, in C++17: ROS 1's message headers do not compile as C++20, and
// flatnav's headers are C++20, so the nodes see flatnav only through this header (plain structs of
// SI values, no flatnav types), and bridge.cpp, a C++20 translation unit, does the work with the
// same NavigationWorld, Navigator and Simulation that `flatnav run` uses. No ROS type appears here
// either: a ROS 2 port rewrites the nodes, not this.

#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace flatnav::ros_bridge {

/// A nav_msgs/OccupancyGrid's content: row-major from the origin cell (x fastest), -1 unknown, else
/// the occupancy in percent. Origin: the world position of cell (0, 0)'s outer corner, unrotated.
struct GridData {
  int width = 0, height = 0;
  double resolution_m = 0.0, origin_x_m = 0.0, origin_y_m = 0.0;
  std::vector<std::int8_t> data;
};

/// The planar state of the ball and the lean, both axes (world frame, SI units, radians).
struct PlanarStateData {
  double x_m = 0.0, y_m = 0.0, vx_mps = 0.0, vy_mps = 0.0;
  double lean_x_rad = 0.0, lean_y_rad = 0.0, lean_rate_x_radps = 0.0, lean_rate_y_radps = 0.0;
};

/// All eight values finite.
[[nodiscard]] inline bool finite(const PlanarStateData& s) {
  for (double v :
       {s.x_m, s.y_m, s.vx_mps, s.vy_mps, s.lean_x_rad, s.lean_y_rad, s.lean_rate_x_radps, s.lean_rate_y_radps})
    if (!std::isfinite(v)) return false;
  return true;
}

/// One sample of a plan: time (s, on the plan's clock), the state, the lean acceleration and the
/// Eq. 19 torque feed-forward (N m) of both axes.
struct TrajectoryPoint {
  double t_s = 0.0;
  PlanarStateData state;
  double lean_accel_x_radps2 = 0.0, lean_accel_y_radps2 = 0.0;
  double torque_x_nm = 0.0, torque_y_nm = 0.0;
};

/// Everything the planner node reads from the parameter server (the CLI's defaults when empty/zero).
struct PlannerConfig {
  std::string robot_yaml;       ///< Robot parameter YAML; empty: the built-in CMU ballbot.
  std::string primitives_yaml;  ///< Primitive library YAML; empty: generated for the robot.
  double time_budget_ms = 2000.0;
  double tracking_margin_m = 0.1;
  /// A plan from a moving state (a new goal while driving, or on a stop after a push) starts where the
  /// reference will be this long (plan-clock seconds) after it is asked for, and takes over there;
  /// its search must end within it (on a clock that runs faster than the wall clock, more).
  double search_horizon_s = 0.2;
  /// The wall-time budget of that search: it must end before the hand-over, search_horizon_s later
  /// on the plan's clock. A search past it answers with the budget exhausted, and the robot carries on.
  double moving_search_budget_ms = 150.0;
};

/// A plan copied out of the planner, for another thread to sample (the node publishes from one, so
/// that sampling a long plan never holds up a control step). Cheap to copy: the plan is shared.
class PlanCopy {
 public:
  PlanCopy();
  ~PlanCopy();
  PlanCopy(const PlanCopy&);
  PlanCopy& operator=(const PlanCopy&);
  [[nodiscard]] bool empty() const;
  /// The plan sampled every dt_s from its start, on the plan's clock (empty for an empty plan).
  [[nodiscard]] std::vector<TrajectoryPoint> sample(double dt_s) const;

 private:
  friend class Planner;
  struct Data;
  std::shared_ptr<const Data> data_;
};

/// What the planner answers for one control step.
struct ControlStep {
  bool tracking = false;      ///< False: no plan to follow (no map, no goal, or none found).
  bool new_plan = false;      ///< The plan changed this step (a goal's first plan, a rejoin, a stop or a search).
  bool dropped_plan = false;  ///< The goal's search found no plan: there is none now (hold).
  PlanCopy plan;              ///< When new_plan: the plan now followed.
  bool stopping = false;      ///< Following a stopping trajectory.
  bool arrived = false;       ///< At the goal and settled.
  double lean_command_limit_rad = 0.0;
  TrajectoryPoint reference;  ///< The state to track now, with its feed-forward.
  /// When anything happened: "plan ok" (a goal's plan; "plan ok (new map)" after a map), "no plan: why",
  /// or a re-plan's kind ("rejoin", "stop", "search") and status.
  std::string event;
  double event_ms = 0.0;  ///< Its wall time.
};

/// A map made ready for planning (its clearance field and footprint grids built): the long part of
/// taking a new map, which a node does off its control thread. Cheap to move.
class ObstacleLayer;  // laser.hpp

class PreparedMap {
 public:
  PreparedMap();
  ~PreparedMap();
  PreparedMap(PreparedMap&&) noexcept;
  PreparedMap& operator=(PreparedMap&&) noexcept;
  /// Empty when the map can be used; else why not.
  [[nodiscard]] const std::string& problem() const { return problem_; }

 private:
  friend class Planner;
  struct Data;
  std::unique_ptr<Data> data_;
  std::string problem_;
};

/// What a Planner no longer uses (an old map's world, a navigator whose search may still be
/// running): destroying it can take as long as that search, so a node takes it out under its lock
/// (Planner::take_retired) and lets it go outside. Cheap to move.
class Retired {
 public:
  Retired();
  ~Retired();
  Retired(Retired&&) noexcept;
  Retired& operator=(Retired&&) noexcept;

 private:
  friend class Planner;
  struct Data;
  std::unique_ptr<Data> data_;
};

/// The navigation of `flatnav run` as a node drives it: a map, a goal, and one answer per control
/// step. Searches run on a worker thread of the navigator's: set_goal and set_map ask for one and
/// return at once, and a later step reports the plan (event "plan ok") or why there is none.
class Planner {
 public:
  /// Throws std::runtime_error with a one-line reason on a bad robot or primitive file.
  explicit Planner(const PlannerConfig& config);
  ~Planner();
  Planner(const Planner&) = delete;
  Planner& operator=(const Planner&) = delete;

  /// Takes a new map; the goal, if any, is planned again from `measured` (the answer in a later step:
  /// "plan ok (new map)", or "no plan: why"). Empty: the map is taken; else why not. The same as
  /// use_map(prepare_map(grid), ...).
  [[nodiscard]] std::string set_map(const GridData& grid, const PlanarStateData& measured, double t_s);
  /// The long part of set_map. It reads only what the constructor loaded, so it may run on another
  /// thread while step() runs.
  [[nodiscard]] PreparedMap prepare_map(const GridData& grid) const;
  /// The same for the static map with what the layer's scans have seen. The layer's clearance field
  /// is first brought up to date from the cells the scans changed (far quicker than the whole map's),
  /// then copied into the world: the layer changes, so call it from the thread that integrates scans.
  [[nodiscard]] PreparedMap prepare_map(ObstacleLayer& layer) const;
  /// The quick part of set_map: the prepared map replaces the old one (its problem, if any, is returned
  /// and the old map kept).
  [[nodiscard]] std::string use_map(PreparedMap map, const PlanarStateData& measured, double t_s);
  /// Whether `plan` (a copy of the one followed) touches the prepared map's obstacles with the
  /// footprint (and the tracking margin) anywhere from t_s on; false for an empty plan. Reads only
  /// its arguments, so it may run on another thread while step() runs.
  [[nodiscard]] static bool plan_blocked(const PlanCopy& plan, const PreparedMap& map, double t_s);
  /// Brakes to a stop from `measured` within the limits (checked against the map) and forgets the
  /// goal: the robot stands where the stop ends. Empty: stopping (or nothing to stop); else why not.
  [[nodiscard]] std::string stop(double t_s, const PlanarStateData& measured);
  /// Hands over what the planner no longer uses, to be destroyed by the caller (see Retired).
  [[nodiscard]] Retired take_retired();
  /// From now on set_goal and use_map ask for their search without waking the search's thread: the
  /// caller wakes it with take_wakeup() once it has let go of a lock that a control step waits for
  /// (a wake-up is a system call, and on a virtual machine one took milliseconds at times).
  void hold_wakeups();
  /// What wakes the search's thread for the searches asked for since the last call (empty: none).
  /// It may be called after the caller's lock is released: it holds the thread's mailbox alive.
  [[nodiscard]] std::function<void()> take_wakeup();
  /// The plan followed now (empty: none).
  [[nodiscard]] PlanCopy current_plan() const;
  /// The goal being driven to, if any: (x, y) in the planning frame.
  [[nodiscard]] bool goal(double& x_m, double& y_m) const;
  /// Asks for a plan to the goal (from where the plan followed will be, or from the robot at rest).
  /// Empty: asked (the answer in a later step); else why not, at once: no map yet, off the map, not
  /// finite, "no plan: " in collision or unreachable (then any plan is dropped: hold).
  [[nodiscard]] std::string set_goal(double x_m, double y_m, const PlanarStateData& measured, double t_s);
  /// The answer for the control step at t_s (the plan's clock) from the measured state.
  [[nodiscard]] ControlStep step(double t_s, const PlanarStateData& measured);
  /// A plan is followed, or one is being searched for a goal.
  [[nodiscard]] bool has_plan() const;
  [[nodiscard]] double control_period_s() const;
  [[nodiscard]] double lean_limit_rad() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// The simulated ballbot (nonlinear plant, cascaded controller) following a trajectory.
class Sim {
 public:
  /// Starts at rest at (x_m, y_m). Throws std::runtime_error on a bad robot file.
  Sim(const std::string& robot_yaml, double x_m, double y_m);
  ~Sim();
  Sim(const Sim&) = delete;
  Sim& operator=(const Sim&) = delete;

  /// The trajectory to follow from now on (sorted by time; empty: hold position).
  void follow(std::vector<TrajectoryPoint> trajectory);
  /// The lean command limit (not positive: kept) and whether the trajectory it follows is a stop.
  void follow_limits(double lean_command_limit_rad, bool stopping);
  /// Adds (vx, vy) m/s to the ball at the next step.
  void push(double vx_mps, double vy_mps);
  /// One control period; false once the robot has fallen.
  bool step();
  [[nodiscard]] double time_s() const;
  [[nodiscard]] double control_period_s() const;
  [[nodiscard]] PlanarStateData state() const;
  [[nodiscard]] bool fell() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// The occupancy grid of a map_server YAML map, as map_server publishes it (trinary: 0 free, 100
/// occupied, -1 unknown). Throws std::runtime_error with a one-line reason.
[[nodiscard]] GridData read_map_yaml(const std::string& path);

/// The state given in a frame whose origin sits at (x, y) turned by yaw in the planning frame, in the
/// planning frame (primitives/planar_frames.hpp; the yaw of a tf rotation from yaw_of_quaternion).
[[nodiscard]] PlanarStateData in_parent_frame(const PlanarStateData& s, double x_m, double y_m, double yaw_rad);
[[nodiscard]] double yaw_of_quaternion(double w, double x, double y, double z);
/// The lean (x, y; rad) of an orientation, from its up axis: right for any yaw (primitives/planar_frames.hpp).
[[nodiscard]] std::array<double, 2> lean_of_quaternion(double w, double x, double y, double z);

/// The lean as the body's orientation, (x, y, z, w): flatnav's one ROS convention (primitives/planar_frames.hpp),
/// which `flatnav run --bag` writes too.
[[nodiscard]] std::array<double, 4> lean_quaternion_xyzw(double lean_x_rad, double lean_y_rad);

}  // namespace flatnav::ros_bridge
