#include "flatnav/io/primitive_library_yaml.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "flatnav/io/input_error.hpp"
#include "flatnav/io/robot_yaml.hpp"
#include "yaml_helpers.hpp"

namespace flatnav {
namespace {

constexpr const char* kFormat = "flatnav-primitives/1";
constexpr double kRadToDeg = 180.0 / M_PI;

std::string num(double v) {
  char buffer[40];
  std::snprintf(buffer, sizeof buffer, "%.17g", v);
  return buffer;
}

template <typename Range>
std::string list(const Range& values) {
  std::string out = "[";
  bool first = true;
  for (double v : values) out += (first ? "" : ", ") + num(v), first = false;
  return out + "]";
}

std::vector<double> number_list(const YAML::Node& node, const std::string& source, const std::string& what,
                                std::size_t exact_size = 0) {
  if (!node.IsDefined() || !node.IsSequence()) throw InputError(source, what + " must be a list of numbers");
  if (exact_size != 0 && node.size() != exact_size) {
    throw InputError(source, what + " must have " + std::to_string(exact_size) + " numbers");
  }
  std::vector<double> out;
  for (std::size_t i = 0; i < node.size(); ++i) out.push_back(io::to_finite_number(node[i], source, what));
  return out;
}

std::array<double, 2> pair(const YAML::Node& node, const std::string& source, const std::string& what) {
  const auto v = number_list(node, source, what, 2);
  return {v[0], v[1]};
}

std::string lattice_yaml(const LatticeConfig& c) {
  return "{resolution_m: " + num(c.resolution_m) + ", speeds_mps: " + list(c.speeds_mps) +
         ", directions: " + std::to_string(c.directions) + ", durations_s: " + list(c.durations_s) +
         ", rest_steps_m: " + list(c.rest_steps_m) + ", lean_limit_deg: " + num(c.lean_limit_rad * kRadToDeg) +
         ", speed_limit_mps: " + num(c.speed_limit_mps) + "}";
}

LatticeConfig lattice_from(const YAML::Node& map, const std::string& source, LatticeConfig c) {
  if (!map.IsDefined() || !map.IsMap()) throw InputError(source, "lattice must be a map");
  io::reject_unknown_keys(
      map,
      {"resolution_m", "speeds_mps", "directions", "durations_s", "rest_steps_m", "lean_limit_deg", "speed_limit_mps"},
      source, "lattice: ");
  if (auto v = io::optional_number(map, "resolution_m", source, "")) c.resolution_m = *v;
  if (map["speeds_mps"].IsDefined()) c.speeds_mps = number_list(map["speeds_mps"], source, "speeds_mps");
  if (auto v = io::optional_number(map, "directions", source, "")) {
    if (*v != std::floor(*v)) throw InputError(source, "directions must be a whole number");
    c.directions = static_cast<int>(std::clamp(*v, -1.0, 1000.0));
  }
  if (map["durations_s"].IsDefined()) c.durations_s = number_list(map["durations_s"], source, "durations_s");
  if (map["rest_steps_m"].IsDefined()) c.rest_steps_m = number_list(map["rest_steps_m"], source, "rest_steps_m");
  if (auto v = io::optional_number(map, "lean_limit_deg", source, "")) c.lean_limit_rad = *v / kRadToDeg;
  if (auto v = io::optional_number(map, "speed_limit_mps", source, "")) c.speed_limit_mps = *v;
  if (const Validation v = c.validate(); !v.valid()) throw InputError(source, v.problem);
  return c;
}

Primitive primitive_from(const YAML::Node& node, std::size_t index, const std::string& source) {
  const std::string where = "primitives[" + std::to_string(index) + "].";
  if (!node.IsMap()) throw InputError(source, where + " must be a map");
  io::reject_unknown_keys(node,
                          {"id", "start_velocity", "end_velocity", "displacement", "duration_s", "cost",
                           "coefficients_x", "coefficients_y"},
                          source, where);
  Primitive p;
  const auto id = io::optional_number(node, "id", source, where);
  const auto duration = io::optional_number(node, "duration_s", source, where);
  const auto cost = io::optional_number(node, "cost", source, where);
  if (!id || !duration || !cost) throw InputError(source, where + "id, duration_s and cost are required");
  if (!(*duration > 0.0)) throw InputError(source, where + "duration_s must be positive");
  if (!(*cost > 0.0)) throw InputError(source, where + "cost must be positive");
  if (!(*id >= 0.0 && *id <= std::numeric_limits<int>::max()) || *id != std::floor(*id))
    throw InputError(source, where + "id must be a whole number from 0");
  p.id = static_cast<int>(*id);
  p.duration_s = *duration;
  p.cost = *cost;
  p.start_velocity_mps = pair(node["start_velocity"], source, where + "start_velocity");
  p.end_velocity_mps = pair(node["end_velocity"], source, where + "end_velocity");
  p.displacement_m = pair(node["displacement"], source, where + "displacement");
  const auto cx = number_list(node["coefficients_x"], source, where + "coefficients_x", 10);
  const auto cy = number_list(node["coefficients_y"], source, where + "coefficients_y", 10);
  std::copy(cx.begin(), cx.end(), p.segment.x.coefficients.begin());
  std::copy(cy.begin(), cy.end(), p.segment.y.coefficients.begin());
  p.segment.x.duration_s = p.segment.y.duration_s = p.duration_s;
  return p;
}

}  // namespace

std::string library_to_yaml(const RobotModel& robot, const PrimitiveLibrary& library) {
  std::string out = std::string("format: ") + kFormat + "\nrobot: " + robot_to_yaml(robot) +
                    "\nlattice: " + lattice_yaml(library.lattice) + "\nprimitives:\n";
  for (const Primitive& p : library.primitives) {
    out += "  - id: " + std::to_string(p.id) + "\n    start_velocity: " + list(p.start_velocity_mps) +
           "\n    end_velocity: " + list(p.end_velocity_mps) + "\n    displacement: " + list(p.displacement_m) +
           "\n    duration_s: " + num(p.duration_s) + "\n    cost: " + num(p.cost) +
           "\n    coefficients_x: " + list(p.segment.x.coefficients) +
           "\n    coefficients_y: " + list(p.segment.y.coefficients) + "\n";
  }
  return out;
}

LibraryFile parse_library_yaml(const std::string& text, const std::string& source) {
  return io::guard_yaml(source, [&] {
    const YAML::Node root = io::parse_yaml_map(text, source);
    io::reject_unknown_keys(root, {"format", "robot", "lattice", "primitives"}, source, "");
    const YAML::Node format = root["format"];
    if (!format.IsDefined() || !format.IsScalar() || format.Scalar() != kFormat) {
      throw InputError(source, std::string("not a primitive library (format must be ") + kFormat + ")");
    }
    if (!root["robot"].IsDefined() || !root["robot"].IsMap())
      throw InputError(source, "robot must be a map of parameters");
    LibraryFile file;
    file.robot = parse_robot_yaml(YAML::Dump(root["robot"]), source);
    file.library.lattice = lattice_from(root["lattice"], source, default_lattice(file.robot));
    const YAML::Node primitives = root["primitives"];
    if (!primitives.IsDefined() || !primitives.IsSequence()) throw InputError(source, "primitives must be a list");
    for (std::size_t i = 0; i < primitives.size(); ++i)
      file.library.primitives.push_back(primitive_from(primitives[i], i, source));
    return file;
  });
}

LibraryFile read_library_yaml(const std::string& path) { return parse_library_yaml(io::read_text_file(path), path); }

LatticeConfig parse_lattice_yaml(const std::string& text, const std::string& source, const RobotModel& robot) {
  return io::guard_yaml(source,
                        [&] { return lattice_from(io::parse_yaml_map(text, source), source, default_lattice(robot)); });
}

LatticeConfig read_lattice_yaml(const std::string& path, const RobotModel& robot) {
  return parse_lattice_yaml(io::read_text_file(path), path, robot);
}

PrimitiveLibrary load_library(const std::string& path, const Robot& robot) {
  if (path.empty()) return generate_library(robot.flat(), default_lattice(robot.model()));
  LibraryFile file = read_library_yaml(path);
  if (const std::string key = first_differing_key(file.robot, robot.model()); !key.empty()) {
    throw InputError(path, "was made for another robot: its " + key +
                               " differs from the robot's (regenerate it, or pass its --robot)");
  }
  if (std::abs(file.library.lattice.lean_limit_rad - robot.limits().normal.lean_limit_rad) > 1e-12) {
    throw InputError(path,
                     "was made for another lean limit: its lattice lean_limit_deg differs from the robot's lean_limit");
  }
  if (std::abs(file.library.lattice.speed_limit_mps - robot.limits().normal.speed_limit_mps) > 1e-12) {
    throw InputError(path, "was made for another speed limit: its lattice speed_limit_mps differs from the robot's");
  }
  return std::move(file.library);
}

}  // namespace flatnav
