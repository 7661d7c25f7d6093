// flatnav's flat-output core from Python: the robot and its limits, keyframes with free conditions,
// segment and chain solves (stretched to the limits, or timed automatically), trajectories sampled
// as NumPy columns, and primitive libraries.

#include <pybind11/stl.h>

#include <cmath>
#include <cstddef>
#include <span>

#include "bindings.hpp"
#include "flatnav/io/input_checks.hpp"
#include "flatnav/io/input_error.hpp"
#include "flatnav/io/output_files.hpp"
#include "flatnav/io/primitive_library_yaml.hpp"
#include "flatnav/io/robot_yaml.hpp"
#include "flatnav/primitives/auto_timing.hpp"
#include "flatnav/primitives/keyframe.hpp"
#include "flatnav/primitives/lattice.hpp"
#include "flatnav/primitives/time_scaling.hpp"
#include "flatnav/primitives/trajectory_sampling.hpp"

namespace flatnav::python {
namespace {

/// What every solve returns: a status (its to_string; "ok" when the trajectory is there), and the
/// figures the solve knows.
struct SolveResult {
  std::string status = "ok";
  std::optional<Trajectory> trajectory;
  double cost = 0.0;
  double stretch_factor = 1.0;
  int evaluations = 0;
};

/// The trajectory's figures, computed when asked for (a solve returns as soon as it has solved).
double max_lean_of(const SolveResult& r) {
  return r.trajectory ? max_combined_lean_rad(r.trajectory->chain, r.trajectory->constants.gravity_mps2) : 0.0;
}
double max_speed_of(const SolveResult& r) {
  return r.trajectory ? max_speed_mps(r.trajectory->chain, r.trajectory->constants) : 0.0;
}
std::vector<double> durations_of(const SolveResult& r) {
  std::vector<double> out;
  if (r.trajectory)
    for (const PlanarSegment& s : r.trajectory->chain.segments) out.push_back(s.duration_s());
  return out;
}

SolveResult failed(SolveStatus status) {
  SolveResult r;
  r.status = std::string(to_string(status));
  return r;
}

SolveResult from_chain(const Chain& chain, const FlatConstants& k, double cost) {
  SolveResult r;
  r.trajectory = Trajectory{chain, k};
  r.cost = cost;
  return r;
}

void require_keyframes(const std::vector<Keyframe>& keyframes) {
  if (keyframes.size() < 2) throw InputError("keyframes", "need at least two");
}

std::vector<double> durations_or_times(const std::vector<Keyframe>& keyframes,
                                       const std::optional<std::vector<double>>& durations_s) {
  if (durations_s) {
    if (durations_s->size() + 1 != keyframes.size())
      throw InputError("durations_s", "need one per segment (" + std::to_string(keyframes.size() - 1) + ")");
    for (double d : *durations_s) io::require_positive("durations_s", d);
    return *durations_s;
  }
  std::vector<double> out;
  for (std::size_t i = 1; i < keyframes.size(); ++i) {
    const double d = keyframes[i].t_s - keyframes[i - 1].t_s;
    if (!(std::isfinite(d) && d > 0.0)) throw InputError("keyframes", "times must increase (or give durations_s)");
    out.push_back(d);
  }
  return out;
}

SolveResult solve_segment_py(const Robot& robot, const Keyframe& from, const Keyframe& to, double duration_s,
                             bool stretch) {
  const FlatConstants& k = robot.flat();
  const PlanarProblem problem = planar_problem(from, to);
  if (!stretch) {
    const PlanarSolution s = solve_planar(k, problem, duration_s);
    if (s.status != SolveStatus::kOk) return failed(s.status);
    return from_chain(Chain{{s.segment}, from.t_s}, k, planar_crackle_cost(s.segment));
  }
  const Limits& limits = robot.limits();
  const StretchResult s =
      stretch_to_limits(k, problem, duration_s, limits.normal.lean_limit_rad, limits.normal.speed_limit_mps);
  if (s.status != SolveStatus::kOk) return failed(s.status);
  SolveResult r = from_chain(Chain{{s.segment}, from.t_s}, k, planar_crackle_cost(s.segment));
  r.stretch_factor = s.stretch_factor;
  return r;
}

SolveResult solve_chain_py(const Robot& robot, const std::vector<Keyframe>& keyframes,
                           const std::vector<double>& durations_s) {
  const ChainSolution s = solve_chain(robot.flat(), keyframes, durations_s);
  if (s.status != SolveStatus::kOk) return failed(s.status);
  return from_chain(s.chain, robot.flat(), s.cost);
}

SolveResult stretch_chain_py(const Robot& robot, const std::vector<Keyframe>& keyframes,
                             const std::vector<double>& durations_s) {
  const ChainStretch s = stretch_chain(robot.flat(), keyframes, durations_s, robot.limits().normal);
  if (s.status != SolveStatus::kOk) return failed(s.status);
  SolveResult r = from_chain(s.chain, robot.flat(), s.cost);
  r.stretch_factor = s.stretch_factor;
  return r;
}

SolveResult auto_time_py(const Robot& robot, const std::vector<Keyframe>& keyframes, double smoothness_weight) {
  AutoTimingOptions options = auto_timing_within(robot.limits().normal);
  options.smoothness_weight = smoothness_weight;
  const AutoTimingResult s = auto_time_chain(robot.flat(), keyframes, options);
  if (s.status != SolveStatus::kOk) return failed(s.status);
  SolveResult r = from_chain(s.chain, robot.flat(), s.cost);
  r.stretch_factor = s.stretch_factor;
  r.evaluations = s.evaluations;
  return r;
}

py::dict state_dict(const TrajectorySample& s) {
  py::dict out;
  for (const auto& [name, offset] : trajectory_columns())
    out[name] = *reinterpret_cast<const double*>(reinterpret_cast<const char*>(&s) + offset);
  return out;
}

}  // namespace

const std::vector<std::pair<const char*, std::size_t>>& trajectory_columns() {
  using S = TrajectorySample;
  static const std::vector<std::pair<const char*, std::size_t>> columns{
      {"t", offsetof(S, t_s)},
      {"x", offsetof(S, x) + offsetof(AxisState, x_m)},
      {"y", offsetof(S, y) + offsetof(AxisState, x_m)},
      {"vx", offsetof(S, x) + offsetof(AxisState, v_mps)},
      {"vy", offsetof(S, y) + offsetof(AxisState, v_mps)},
      {"lean_x", offsetof(S, x) + offsetof(AxisState, lean_rad)},
      {"lean_y", offsetof(S, y) + offsetof(AxisState, lean_rad)},
      {"lean_rate_x", offsetof(S, x) + offsetof(AxisState, lean_rate_radps)},
      {"lean_rate_y", offsetof(S, y) + offsetof(AxisState, lean_rate_radps)},
      {"lean_accel_x", offsetof(S, x) + offsetof(AxisState, lean_accel_radps2)},
      {"lean_accel_y", offsetof(S, y) + offsetof(AxisState, lean_accel_radps2)},
      {"theta_x", offsetof(S, ball_angle_x_rad)},
      {"theta_y", offsetof(S, ball_angle_y_rad)},
      {"tau_x", offsetof(S, torque_x_nm)},
      {"tau_y", offsetof(S, torque_y_nm)}};
  return columns;
}

py::dict sample_columns(std::vector<TrajectorySample> samples) {
  return record_columns(std::move(samples), trajectory_columns());
}

void require_finite(const char* name, double value) {
  if (!std::isfinite(value)) throw InputError(name, "must be a finite number");
}

RobotArgument::RobotArgument(const py::object& robot) {
  if (py::isinstance<Robot>(robot)) {
    robot_ = &robot.cast<const Robot&>();  // the Python object outlives the call
    return;
  }
  if (robot.is_none()) {
    owned_.emplace();
  } else if (py::isinstance<py::str>(robot)) {
    owned_.emplace(load_robot(robot.cast<std::string>()));
  } else {
    throw InputError("robot", "expected a flatnav.Robot, a robot YAML path or None");
  }
  robot_ = &*owned_;
}

Robot robot_or_default(const py::object& robot) { return RobotArgument(robot).get(); }

void bind_primitives(py::module_& m) {
  py::class_<ChainLimits>(m, "ChainLimits", "The lean and speed limits a plan keeps.")
      .def_readonly("lean_limit_rad", &ChainLimits::lean_limit_rad)
      .def_readonly("speed_limit_mps", &ChainLimits::speed_limit_mps);
  py::class_<Limits>(m, "Limits", "The robot's limits: normal driving and recovery.")
      .def_readonly("normal", &Limits::normal)
      .def_readonly("emergency_lean_rad", &Limits::emergency_lean_rad)
      .def_readonly("gravity_mps2", &Limits::gravity_mps2)
      .def_property_readonly("lean_limit_rad", [](const Limits& l) { return l.normal.lean_limit_rad; })
      .def_property_readonly("speed_limit_mps", [](const Limits& l) { return l.normal.speed_limit_mps; });

  py::class_<Robot>(m, "Robot", "A ballbot: its parameters, flat-map constants and limits. Immutable.")
      .def(py::init([](const std::string& yaml) { return load_robot(yaml); }), py::arg("yaml") = "",
           "The robot of a robot YAML file; no file: the CMU ballbot (500 Hz, 5 degree lean limit).")
      .def_property_readonly("limits", &Robot::limits)
      .def_property_readonly("footprint_radius_m", &Robot::footprint_radius_m)
      .def_property_readonly("control_period_s", &Robot::control_period_s)
      .def_property_readonly("control_rate_hz", [](const Robot& r) { return r.model().control_rate_hz; })
      .def_property_readonly("lambda1", [](const Robot& r) { return r.flat().lambda1; })
      .def_property_readonly("lambda2", [](const Robot& r) { return r.flat().lambda2; })
      .def_property_readonly("ball_radius_m", [](const Robot& r) { return r.flat().radius_m; })
      .def_property_readonly("gravity_mps2", [](const Robot& r) { return r.flat().gravity_mps2; })
      .def(
          "to_yaml", [](const Robot& r) { return robot_to_yaml(r.model()); }, "The robot YAML of its parameters.");

  py::class_<KeyframeAxis>(m, "Axis", "Conditions on one axis at a keyframe; None leaves a quantity free.")
      .def(py::init<std::optional<double>, std::optional<double>, std::optional<double>, std::optional<double>,
                    std::optional<double>>(),
           py::arg("x_m") = py::none(), py::arg("v_mps") = py::none(), py::arg("lean_rad") = py::none(),
           py::arg("lean_rate_radps") = py::none(), py::arg("lean_accel_radps2") = py::none())
      .def_readwrite("x_m", &KeyframeAxis::x_m)
      .def_readwrite("v_mps", &KeyframeAxis::v_mps)
      .def_readwrite("lean_rad", &KeyframeAxis::lean_rad)
      .def_readwrite("lean_rate_radps", &KeyframeAxis::lean_rate_radps)
      .def_readwrite("lean_accel_radps2", &KeyframeAxis::lean_accel_radps2);
  m.def(
      "at_rest",
      [](double x_m) {
        return KeyframeAxis{x_m, 0.0, 0.0, 0.0, 0.0};
      },
      py::arg("x_m"), "An axis at rest at x_m: velocity, lean, lean rate and lean acceleration 0.");

  py::class_<Keyframe>(m, "Keyframe", "What a trajectory must meet at one instant, per axis.")
      .def(py::init([](double t_s, const KeyframeAxis& x, const KeyframeAxis& y) {
             return Keyframe{t_s, {x, y}};
           }),
           py::arg("t_s"), py::arg("x"), py::arg("y"))
      .def_readwrite("t_s", &Keyframe::t_s)
      .def_property(
          "x", [](const Keyframe& k) { return k.axes[0]; }, [](Keyframe& k, const KeyframeAxis& a) { k.axes[0] = a; })
      .def_property(
          "y", [](const Keyframe& k) { return k.axes[1]; }, [](Keyframe& k, const KeyframeAxis& a) { k.axes[1] = a; });

  py::class_<Trajectory>(m, "Trajectory", "A chain of nonic flat-output segments, with its robot's constants.")
      .def_property_readonly("duration_s", [](const Trajectory& t) { return t.chain.duration_s(); })
      .def_property_readonly("start_time_s", [](const Trajectory& t) { return t.chain.start_time_s; })
      .def_property_readonly("end_time_s", [](const Trajectory& t) { return t.chain.end_time_s(); })
      .def_property_readonly("segment_count", [](const Trajectory& t) { return t.chain.segments.size(); })
      .def_property_readonly("junction_times_s", [](const Trajectory& t) { return t.chain.junction_times_s(); })
      .def(
          "sample",
          [](const Trajectory& t, double dt_s) {
            io::require_positive("dt", dt_s);
            std::vector<TrajectorySample> samples;
            {
              py::gil_scoped_release release;
              samples = sample_trajectory(t.constants, t.chain, dt_s);
            }
            return sample_columns(std::move(samples));
          },
          py::arg("dt"),
          "Samples every dt seconds from start to end: a dict of NumPy arrays named as the trajectory "
          "CSV's columns (t, x, y, vx, vy, lean_x, lean_y, lean_rate_*, lean_accel_*, theta_*, tau_*), SI "
          "units and radians. The arrays are read-only views of one buffer.")
      .def(
          "state",
          [](const Trajectory& t, double t_s) {
            require_finite("t", t_s);
            return state_dict(t.chain.value(t.constants, t_s));
          },
          py::arg("t"), "The full state at time t (clamped to the trajectory), as a dict of floats.");

  py::class_<SolveResult>(m, "SolveResult", "A solve's status (\"ok\" when it has a trajectory) and figures.")
      .def_readonly("status", &SolveResult::status)
      .def_property_readonly("ok", [](const SolveResult& r) { return r.trajectory.has_value(); })
      .def_readonly("trajectory", &SolveResult::trajectory)
      .def_readonly("cost", &SolveResult::cost, "Crackle, summed over both axes and all segments.")
      .def_readonly("stretch_factor", &SolveResult::stretch_factor)
      .def_property_readonly("max_lean_rad", &max_lean_of, "The combined lean's maximum (exact), rad.")
      .def_property_readonly("max_speed_mps", &max_speed_of)
      .def_property_readonly("durations_s", &durations_of)
      .def_readonly("evaluations", &SolveResult::evaluations);

  m.def(
      "solve_segment",
      [](const py::object& robot, const Keyframe& from, const Keyframe& to, double duration_s, bool stretch) {
        io::require_positive("duration_s", duration_s);
        const RobotArgument r(robot);
        py::gil_scoped_release release;
        return solve_segment_py(r.get(), from, to, duration_s, stretch);
      },
      py::arg("robot"), py::arg("start"), py::arg("end"), py::arg("duration_s"), py::arg("stretch") = false,
      "The minimum-crackle nonic from start to end in duration_s (the keyframes' times are ignored but "
      "the start's). stretch: lengthened to the shortest duration that keeps the robot's lean and speed "
      "limits.");
  m.def(
      "solve_chain",
      [](const py::object& robot, const std::vector<Keyframe>& keyframes,
         const std::optional<std::vector<double>>& durations_s, bool stretch) {
        require_keyframes(keyframes);
        const std::vector<double> durations = durations_or_times(keyframes, durations_s);
        const Robot r = robot_or_default(robot);
        py::gil_scoped_release release;
        return stretch ? stretch_chain_py(r, keyframes, durations) : solve_chain_py(r, keyframes, durations);
      },
      py::arg("robot"), py::arg("keyframes"), py::arg("durations_s") = py::none(), py::arg("stretch") = false,
      "The minimum-crackle C4 chain through the keyframes, with durations_s (one per segment) or the "
      "keyframes' times. stretch: all durations scaled by the least factor that keeps the limits.");
  m.def(
      "auto_time",
      [](const py::object& robot, const std::vector<Keyframe>& keyframes, double smoothness_weight) {
        require_keyframes(keyframes);
        io::require_positive("smoothness_weight", smoothness_weight);
        const Robot r = robot_or_default(robot);
        py::gil_scoped_release release;
        return auto_time_py(r, keyframes, smoothness_weight);
      },
      py::arg("robot"), py::arg("keyframes"), py::arg("smoothness_weight") = 0.1,
      "Chooses the segment durations (the keyframes' times are ignored but the first's): as fast as the "
      "lean and speed limits allow, traded against crackle by smoothness_weight.");

  py::class_<PrimitiveLibrary>(m, "PrimitiveLibrary", "Flat-output segments between lattice states.")
      .def("__len__", [](const PrimitiveLibrary& l) { return l.primitives.size(); })
      .def_property_readonly("resolution_m", [](const PrimitiveLibrary& l) { return l.lattice.resolution_m; })
      .def_property_readonly("lean_limit_rad", [](const PrimitiveLibrary& l) { return l.lattice.lean_limit_rad; })
      .def_property_readonly("speed_limit_mps", [](const PrimitiveLibrary& l) { return l.lattice.speed_limit_mps; })
      .def(
          "table",
          [](const PrimitiveLibrary& l) {
            return record_columns(l.primitives, {{"start_vx", offsetof(Primitive, start_velocity_mps)},
                                                 {"start_vy", offsetof(Primitive, start_velocity_mps) + sizeof(double)},
                                                 {"end_vx", offsetof(Primitive, end_velocity_mps)},
                                                 {"end_vy", offsetof(Primitive, end_velocity_mps) + sizeof(double)},
                                                 {"dx", offsetof(Primitive, displacement_m)},
                                                 {"dy", offsetof(Primitive, displacement_m) + sizeof(double)},
                                                 {"duration_s", offsetof(Primitive, duration_s)},
                                                 {"cost", offsetof(Primitive, cost)}});
          },
          "The primitives' velocities (m/s), displacements (m), durations (s) and costs, as NumPy columns.")
      .def(
          "trajectory",
          [](const PrimitiveLibrary& l, const Robot& robot, std::size_t i) {
            if (i >= l.primitives.size()) throw py::index_error("no primitive " + std::to_string(i));
            return Trajectory{Chain{{l.primitives[i].segment}, 0.0}, robot.flat()};
          },
          py::arg("robot"), py::arg("index"), "Primitive `index` as a trajectory from the origin.");
  m.def(
      "generate_library",
      [](const py::object& robot, int threads) {
        const Robot r = robot_or_default(robot);
        if (threads < 0) throw InputError("threads", "must be 0 (one per core) or more");
        py::gil_scoped_release release;
        return generate_library(r.flat(), default_lattice(r.model()), nullptr, threads);
      },
      py::arg("robot") = py::none(), py::arg("threads") = 0,
      "The default lattice's primitives for this robot (threads 0: one per core).");
  m.def(
      "load_library",
      [](const std::string& path, const py::object& robot) { return load_library(path, robot_or_default(robot)); },
      py::arg("path"), py::arg("robot") = py::none(), "A primitive library YAML, checked against the robot.");
  m.def(
      "save_library",
      [](const std::string& path, const PrimitiveLibrary& library, const py::object& robot) {
        const std::string yaml = library_to_yaml(robot_or_default(robot).model(), library);
        io::write_atomically(path, [&](std::FILE* f) { std::fputs(yaml.c_str(), f); });
      },
      py::arg("path"), py::arg("library"), py::arg("robot") = py::none(),
      "Writes the library as YAML (all or nothing: a failure leaves no file).");
}

}  // namespace flatnav::python
