// Planning and simulation from Python: a lattice planner kept for query after query, plan() as
// `flatnav plan` plans (the same checks and report), the closed-loop simulation of a trajectory and
// whole trips through the navigator, with their logs as NumPy columns.

#include <pybind11/stl.h>

#include <chrono>
#include <cmath>
#include <mutex>
#include <optional>

#include "bindings.hpp"
#include "flatnav/io/input_checks.hpp"
#include "flatnav/io/input_error.hpp"
#include "flatnav/io/map_readers.hpp"
#include "flatnav/io/primitive_library_yaml.hpp"
#include "flatnav/planner/lattice_planner.hpp"
#include "flatnav/planner/margin.hpp"
#include "flatnav/planner/ompl_keyframes.hpp"
#include "flatnav/planner/planning_map.hpp"
#include "flatnav/trips/trip.hpp"

namespace flatnav::python {
namespace {

constexpr double kDegToRad = M_PI / 180.0;

/// What a plan reports, as `flatnav plan`'s JSON line does, and the trajectory itself.
struct PlanReport {
  std::string status = "no_path";  ///< "ok" or "no_path".
  std::string reason;              ///< Why not (the planner's status), when no_path.
  std::string planner = "lattice";
  double planning_time_ms = 0.0;
  double setup_ms = 0.0;
  long expansions = 0;
  double duration_s = 0.0;
  double min_clearance_m = 0.0;
  double margin_m = 0.0;
  bool margin_kept = false;
  std::array<double, 2> tightest_point_m{};
  double tightest_time_s = 0.0;
  bool smoothed = false;
  std::string source;
  int solutions = 0;
  std::vector<std::array<double, 2>> keyframes_m;
  std::optional<Trajectory> trajectory;
  double control_period_s = 0.002;
};

PlanReport report_of(const MarginPlan& answer, const Robot& robot, const std::string& planner, double setup_ms) {
  const PlanResult& plan = answer.plan;
  PlanReport r;
  r.margin_m = answer.margin.margin_m;
  r.planner = planner;
  r.planning_time_ms = plan.planning_time_ms;
  r.setup_ms = setup_ms;
  r.expansions = plan.expansions;
  r.control_period_s = robot.control_period_s();
  if (!plan.ok()) {
    r.reason = to_string(plan.status);
    return r;
  }
  r.status = "ok";
  r.duration_s = plan.chain.duration_s();
  r.min_clearance_m = plan.min_clearance_m;
  r.margin_kept = answer.margin.kept;
  r.tightest_point_m = answer.margin.tightest_point_m;
  r.tightest_time_s = answer.margin.tightest_time_s;
  r.smoothed = plan.smoothed;
  r.source = to_string(plan.source);
  r.solutions = plan.solutions;
  r.keyframes_m = plan.keyframes_m;
  r.trajectory = Trajectory{plan.chain, robot.flat()};
  return r;
}

std::array<double, 2> point(const std::array<double, 2>& p, const char* name) {
  require_finite(name, p[0]);
  require_finite(name, p[1]);
  return p;
}

std::shared_ptr<const Map> map_of(const py::object& map, const Robot& robot) {
  if (py::isinstance<Map>(map)) return std::make_shared<const Map>(map.cast<Map>());
  if (!py::isinstance<py::str>(map)) throw InputError("map", "expected a flatnav.Map or a map file's path");
  return std::make_shared<const Map>(map_from_file(map.cast<std::string>(), robot, {}));
}

/// The start and the goal finite and on the map, or InputError naming which is not.
void require_endpoints(const OccupancyGrid& grid, const std::array<double, 2>& start,
                       const std::array<double, 2>& goal) {
  io::require_on_map(grid, point(start, "start")[0], start[1], "start");
  io::require_on_map(grid, point(goal, "goal")[0], goal[1], "goal");
}

PrimitiveLibrary library_of(const py::object& primitives, const Robot& robot) {
  if (py::isinstance<PrimitiveLibrary>(primitives)) return primitives.cast<PrimitiveLibrary>();
  if (primitives.is_none() || py::isinstance<py::str>(primitives)) {
    const std::string path = primitives.is_none() ? std::string{} : primitives.cast<std::string>();
    py::gil_scoped_release release;
    return load_library(path, robot);
  }
  throw InputError("primitives", "expected a flatnav.PrimitiveLibrary, a library YAML path or None");
}

/// The options a plan takes beyond its endpoints, checked as the CLI checks them.
struct PlanArguments {
  double time_budget_ms = 2000.0;
  std::optional<double> heuristic_weight;
  bool anytime = false;
  double keyframe_spacing_m = kDefaultKeyframeSpacing_m;
  std::array<double, 2> goal_velocity_mps{};
};

void check(const PlanArguments& a, const Robot& robot) {
  io::require_positive("time_budget_ms", a.time_budget_ms);
  if (a.heuristic_weight && !(*a.heuristic_weight >= 1.0 && *a.heuristic_weight <= 100.0))
    throw InputError("heuristic_weight", "must be a number from 1 to 100");
  if (!std::isfinite(a.keyframe_spacing_m) || !(a.keyframe_spacing_m == 0.0 || a.keyframe_spacing_m >= 0.25))
    throw InputError("keyframe_spacing_m", "must be 0 (off) or a distance of at least 0.25 m");
  point(a.goal_velocity_mps, "goal_velocity");
  if (std::hypot(a.goal_velocity_mps[0], a.goal_velocity_mps[1]) > robot.limits().normal.speed_limit_mps)
    throw InputError("goal_velocity", "is above the robot's speed limit");
}

PlanningProblem problem_of(const Robot& robot, const std::array<double, 2>& start, const std::array<double, 2>& goal,
                           const PlanArguments& a) {
  PlanningProblem problem;
  problem.start = PlanarState{AxisState{start[0], 0, 0, 0, 0}, AxisState{start[1], 0, 0, 0, 0}};
  problem.goal = PlanGoal{goal, a.goal_velocity_mps};
  problem.limits = robot.limits();
  problem.termination.time_budget_ms = a.time_budget_ms;
  return problem;
}

/// A lattice planner of one map, robot and library, kept for query after query (its tables and
/// workspaces built once, here). Queries on one Planner take turns; planners on different threads
/// plan at once.
class Planner {
 public:
  Planner(const py::object& map, const py::object& robot, const py::object& primitives, double margin_m)
      : robot_(robot_or_default(robot)),
        map_(map_of(map, robot_)),
        library_(library_of(primitives, robot_)),
        margin_m_(margin_m) {
    io::require_non_negative("margin_m", margin_m);
    if (const std::string why = extent_problem(map_->grid, library_.lattice.resolution_m); !why.empty())
      throw InputError("map", why);
    py::gil_scoped_release release;
    const auto begin = std::chrono::steady_clock::now();
    const LibraryTablesPtr tables = build_library_tables(robot_.flat(), library_);
    const double radius_m = robot_.footprint_radius_m();
    grown_ = std::make_unique<Planning>(robot_, *map_->field, radius_m + margin_m, library_, tables);
    if (margin_m > 0.0) plain_ = std::make_unique<Planning>(robot_, *map_->field, radius_m, library_, tables);
    setup_ms_ = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - begin).count();
  }

  PlanReport plan(const std::array<double, 2>& start, const std::array<double, 2>& goal, const PlanArguments& a) {
    check(a, robot_);
    require_endpoints(map_->grid, start, goal);
    PlannerOptions options;
    // A weight asked for is kept throughout: no greedier search when it floods.
    if (a.heuristic_weight) options.heuristic_weight = options.flood_weight = *a.heuristic_weight;
    options.anytime = a.anytime;
    options.keyframe_spacing_m = a.keyframe_spacing_m;
    const PlanningProblem problem = problem_of(robot_, start, goal, a);
    py::gil_scoped_release release;
    const std::lock_guard<std::mutex> lock(mutex_);
    Planning& plain = plain_ ? *plain_ : *grown_;
    const MarginPlan answer = plan_keeping_margin(
        robot_.flat(), problem, margin_m_, grown_->map, [&]() -> const PlanningMap& { return plain.map; },
        [&](const PlanningMap& on, const PlanningProblem& p) {
          return (&on == &grown_->map ? *grown_ : plain).lattice.plan(p, options);
        });
    return report_of(answer, robot_, "lattice", setup_ms_);
  }

  [[nodiscard]] const Map& map() const { return *map_; }
  [[nodiscard]] const Robot& robot() const { return robot_; }
  [[nodiscard]] double setup_ms() const { return setup_ms_; }
  [[nodiscard]] double margin_m() const { return margin_m_; }

 private:
  /// One footprint's planning map and the lattice planner on it.
  struct Planning {
    Planning(const Robot& robot, const ClearanceField& field, double radius_m, const PrimitiveLibrary& library,
             LibraryTablesPtr tables)
        : map(field, radius_m), lattice(robot.flat(), map, library, PlannerOptions{}, std::move(tables)) {}
    PlanningMap map;
    LatticePlanner lattice;
  };

  Robot robot_;
  std::shared_ptr<const Map> map_;
  PrimitiveLibrary library_;
  double margin_m_ = kDefaultMargin_m;
  std::unique_ptr<Planning> grown_, plain_;
  double setup_ms_ = 0.0;
  std::mutex mutex_;
};

PlanReport plan_py(const py::object& map, const std::array<double, 2>& start, const std::array<double, 2>& goal,
                   const py::object& robot, const std::string& planner, const py::object& primitives,
                   const PlanArguments& a, double margin_m) {
  if (planner == "lattice") return Planner(map, robot, primitives, margin_m).plan(start, goal, a);
  const std::optional<OmplKeyframeSource> source =
      planner.rfind("ompl-", 0) == 0 ? parse_ompl_source(planner.substr(5)) : std::nullopt;
  if (!source)
    throw InputError("planner",
                     "expected lattice, ompl-rrtconnect, ompl-bitstar or ompl-prmstar, not '" + planner + "'");
  if (a.anytime) throw InputError("anytime", "applies to planner lattice only");
  if (a.heuristic_weight) throw InputError("heuristic_weight", "applies to planner lattice only");
  if (!primitives.is_none()) throw InputError("primitives", "applies to planner lattice only");
  const Robot r = robot_or_default(robot);
  check(a, r);
  io::require_non_negative("margin_m", margin_m);
  const std::shared_ptr<const Map> m = map_of(map, r);
  require_endpoints(m->grid, start, goal);
  OmplPlanOptions ompl;
  ompl.source = *source;
  ompl.keyframe_spacing_m = a.keyframe_spacing_m;
  const PlanningProblem problem = problem_of(r, start, goal, a);
  py::gil_scoped_release release;
  const PlanningMap grown(*m->field, r.footprint_radius_m() + margin_m);
  std::optional<PlanningMap> plain;
  const MarginPlan answer = plan_keeping_margin(
      r.flat(), problem, margin_m, grown,
      [&]() -> const PlanningMap& { return margin_m > 0.0 ? plain.emplace(*m->field, r.footprint_radius_m()) : grown; },
      [&](const PlanningMap& on, const PlanningProblem& p) { return plan_with_ompl(r.flat(), on, p, ompl); });
  return report_of(answer, r, planner, 0.0);
}

py::dict log_columns(std::vector<LogRow> log) {
  using L = LogRow;
  return record_columns(std::move(log), {{"t", offsetof(L, t_s)},
                                         {"x", offsetof(L, x) + offsetof(AxisState, x_m)},
                                         {"y", offsetof(L, y) + offsetof(AxisState, x_m)},
                                         {"vx", offsetof(L, x) + offsetof(AxisState, v_mps)},
                                         {"vy", offsetof(L, y) + offsetof(AxisState, v_mps)},
                                         {"lean_x", offsetof(L, x) + offsetof(AxisState, lean_rad)},
                                         {"lean_y", offsetof(L, y) + offsetof(AxisState, lean_rad)},
                                         {"lean_rate_x", offsetof(L, x) + offsetof(AxisState, lean_rate_radps)},
                                         {"lean_rate_y", offsetof(L, y) + offsetof(AxisState, lean_rate_radps)},
                                         {"ref_x", offsetof(L, ref_x_m)},
                                         {"ref_y", offsetof(L, ref_y_m)},
                                         {"ref_lean_x", offsetof(L, ref_lean_x_rad)},
                                         {"ref_lean_y", offsetof(L, ref_lean_y_rad)},
                                         {"tau_x", offsetof(L, torque_x_nm)},
                                         {"tau_y", offsetof(L, torque_y_nm)}});
}

std::vector<Push> pushes_of(const std::vector<std::array<double, 3>>& pushes) {
  std::vector<Push> out;
  for (const auto& p : pushes) {
    for (double v : p) require_finite("pushes", v);
    if (p[0] < 0.0) throw InputError("pushes", "a push's time must be >= 0");
    out.push_back({p[0], p[1], p[2]});
  }
  return out;
}

/// A simulation's or a trip's outcome, with the log as NumPy columns.
struct SimulationReport {
  py::dict log;
  bool fell = false;
  double max_lean_rad = 0.0;
  int recoveries = 0;
  // Trips only:
  std::string outcome;
  double duration_s = 0.0, final_error_m = 0.0, min_clearance_m = 0.0, planning_time_ms = 0.0;
  int replans = 0, stops = 0;
};

SimulationReport simulate_py(const py::object& robot, const Trajectory& trajectory, const std::string& controller,
                             const std::vector<std::array<double, 3>>& pushes, double settle_s, double imu_noise_deg,
                             unsigned seed, bool recover) {
  const Robot r = robot_or_default(robot);
  SimulationOptions options;
  options.controller = io::parse_controller(controller, "controller");
  options.pushes = pushes_of(pushes);
  io::require_non_negative("settle_s", settle_s);
  io::require_non_negative("imu_noise_deg", imu_noise_deg);
  io::require_sample_count("trajectory", trajectory.chain.duration_s() + settle_s, r.control_period_s());
  options.settle_s = settle_s, options.imu_noise_rad = imu_noise_deg * kDegToRad, options.seed = seed;
  options.recover = recover;
  SimulationResult result;
  {
    py::gil_scoped_release release;
    result = simulate(r, Reference::from_chain(trajectory.chain, trajectory.constants), options);
  }
  SimulationReport out;
  out.fell = result.fell, out.max_lean_rad = result.max_lean_rad, out.recoveries = result.recoveries;
  out.log = log_columns(std::move(result.log));
  return out;
}

SimulationReport run_trip_py(const py::object& map, const std::array<double, 2>& start,
                             const std::array<double, 2>& goal, const py::object& robot, const std::string& controller,
                             const std::vector<std::array<double, 3>>& pushes, double imu_noise_deg, unsigned seed,
                             const py::object& primitives) {
  const Robot r = robot_or_default(robot);
  const std::shared_ptr<const Map> m = map_of(map, r);
  require_endpoints(m->grid, start, goal);
  TripOptions options;
  options.controller = io::parse_controller(controller, "controller");
  options.pushes = pushes_of(pushes);
  io::require_non_negative("imu_noise_deg", imu_noise_deg);
  options.imu_noise_rad = imu_noise_deg * kDegToRad, options.seed = seed;
  PrimitiveLibrary library = library_of(primitives, r);
  if (const std::string why = extent_problem(m->grid, library.lattice.resolution_m); !why.empty())
    throw InputError("map", why);
  TripResult trip;
  {
    py::gil_scoped_release release;
    const NavigationWorld world(r, m->grid, m->field->copy(), std::move(library));
    trip = run_trip(world, start, goal, options);
  }
  SimulationReport out;
  out.outcome = to_string(trip.outcome);
  out.fell = trip.fell(), out.max_lean_rad = trip.simulation.max_lean_rad;
  out.recoveries = trip.simulation.recoveries;
  out.duration_s = trip.duration_s, out.final_error_m = trip.final_error_m;
  out.min_clearance_m = trip.min_clearance_m, out.planning_time_ms = trip.planning_time_ms;
  out.replans = static_cast<int>(trip.replans.size()), out.stops = static_cast<int>(trip.stop_reasons.size());
  out.log = log_columns(std::move(trip.simulation.log));
  return out;
}

}  // namespace

void bind_planning(py::module_& m) {
  py::class_<PlanReport>(m, "PlanReport", "A plan's report, as `flatnav plan` prints it, and its trajectory.")
      .def_readonly("status", &PlanReport::status, "\"ok\" or \"no_path\".")
      .def_readonly("reason", &PlanReport::reason, "Why not, when no_path (the planner's status).")
      .def_readonly("planner", &PlanReport::planner)
      .def_readonly("planning_time_ms", &PlanReport::planning_time_ms)
      .def_readonly("setup_ms", &PlanReport::setup_ms, "The planner's own set-up before the query (not budgeted).")
      .def_readonly("expansions", &PlanReport::expansions)
      .def_readonly("duration_s", &PlanReport::duration_s)
      .def_readonly("min_clearance_m", &PlanReport::min_clearance_m,
                    "The footprint's smallest clearance along the plan (its tightest point's), m.")
      .def_readonly("margin_m", &PlanReport::margin_m, "The margin the plan was asked to keep, m.")
      .def_readonly("margin_kept", &PlanReport::margin_kept,
                    "True when the plan keeps margin_m off every obstacle; false where no path with room for "
                    "it was found, and the plan goes closer (to its tightest point).")
      .def_readonly("tightest_point_m", &PlanReport::tightest_point_m,
                    "Where the footprint's centre is when it passes closest to an obstacle (map frame, m).")
      .def_readonly("tightest_time_s", &PlanReport::tightest_time_s, "When that is, s from the start.")
      .def_readonly("smoothed", &PlanReport::smoothed)
      .def_readonly("source", &PlanReport::source, "Where the keyframes came from: lattice, grid or ompl.")
      .def_readonly("solutions", &PlanReport::solutions)
      .def_readonly("keyframes_m", &PlanReport::keyframes_m)
      .def_readonly("trajectory", &PlanReport::trajectory, "None unless ok.")
      .def(
          "sample",
          [](const PlanReport& r, std::optional<double> dt_s) {
            if (!r.trajectory) throw InputError("sample", "the plan has no trajectory: " + r.reason);
            const double dt = dt_s.value_or(r.control_period_s);
            io::require_positive("dt", dt);
            io::require_sample_count("dt", r.trajectory->chain.duration_s(), dt);
            std::vector<TrajectorySample> samples;
            {
              py::gil_scoped_release release;
              samples = sample_trajectory(r.trajectory->constants, r.trajectory->chain, dt);
            }
            return sample_columns(std::move(samples));
          },
          py::arg("dt") = py::none(),
          "The trajectory every dt seconds (default: the robot's control period), as a dict of NumPy "
          "arrays named as the trajectory CSV's columns.");

  py::class_<PlanArguments>(m, "_PlanArguments")
      .def(py::init([](double time_budget_ms, std::optional<double> heuristic_weight, bool anytime,
                       double keyframe_spacing_m, std::array<double, 2> goal_velocity) {
             return PlanArguments{time_budget_ms, heuristic_weight, anytime, keyframe_spacing_m, goal_velocity};
           }),
           py::arg("time_budget_ms"), py::arg("heuristic_weight"), py::arg("anytime"), py::arg("keyframe_spacing_m"),
           py::arg("goal_velocity"));

  py::class_<Planner>(m, "Planner",
                      "A lattice planner of one map, robot and primitive library, kept for query after query: its "
                      "tables and workspaces are built once, when it is made. Queries on one Planner take turns; "
                      "Planners on different threads plan at once (the GIL is released while they plan).")
      .def(py::init<const py::object&, const py::object&, const py::object&, double>(), py::arg("map"),
           py::arg("robot") = py::none(), py::arg("primitives") = py::none(), py::arg("margin_m") = kDefaultMargin_m)
      .def_property_readonly("margin_m", &Planner::margin_m)
      .def_property_readonly("map", &Planner::map)
      .def_property_readonly("robot", &Planner::robot)
      .def_property_readonly("setup_ms", &Planner::setup_ms)
      .def("_plan", &Planner::plan, py::arg("start"), py::arg("goal"), py::arg("arguments"));

  m.def("_plan", &plan_py, py::arg("map"), py::arg("start"), py::arg("goal"), py::arg("robot"), py::arg("planner"),
        py::arg("primitives"), py::arg("arguments"), py::arg("margin_m"));

  py::class_<SimulationReport>(m, "SimulationReport", "A simulation's or trip's outcome and its log.")
      .def_readonly("log", &SimulationReport::log,
                    "At the control rate: t, x, y, vx, vy, lean_x, lean_y, lean_rate_x, lean_rate_y, ref_x, ref_y, "
                    "ref_lean_x, ref_lean_y, tau_x, tau_y (NumPy arrays, SI units, radians).")
      .def_readonly("fell", &SimulationReport::fell)
      .def_readonly("max_lean_rad", &SimulationReport::max_lean_rad)
      .def_readonly("recoveries", &SimulationReport::recoveries)
      .def_readonly("outcome", &SimulationReport::outcome, "Trips: reached, no plan, fell, lost or gave up.")
      .def_readonly("duration_s", &SimulationReport::duration_s)
      .def_readonly("final_error_m", &SimulationReport::final_error_m)
      .def_readonly("min_clearance_m", &SimulationReport::min_clearance_m)
      .def_readonly("planning_time_ms", &SimulationReport::planning_time_ms)
      .def_readonly("replans", &SimulationReport::replans)
      .def_readonly("stops", &SimulationReport::stops);

  m.def("simulate", &simulate_py, py::arg("robot"), py::arg("trajectory"), py::arg("controller") = "cascaded",
        py::arg("pushes") = std::vector<std::array<double, 3>>{}, py::arg("settle_s") = 3.0,
        py::arg("imu_noise_deg") = 0.0, py::arg("seed") = 1u, py::arg("recover") = false,
        "The nonlinear ballbot tracking the trajectory through a controller (cascaded, inverse-dynamics, "
        "lqr or feedforward), with pushes (t_s, vx_mps, vy_mps), for its duration plus settle_s.");
  m.def("run_trip", &run_trip_py, py::arg("map"), py::arg("start"), py::arg("goal"), py::arg("robot") = py::none(),
        py::arg("controller") = "cascaded", py::arg("pushes") = std::vector<std::array<double, 3>>{},
        py::arg("imu_noise_deg") = 0.0, py::arg("seed") = 1u, py::arg("primitives") = py::none(),
        "A trip as `flatnav run` drives it: a plan from rest at start, then the navigator and the "
        "simulation in lockstep until the robot arrives, falls or gives up.");
}

}  // namespace flatnav::python
