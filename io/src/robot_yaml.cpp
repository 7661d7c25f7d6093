#include "flatnav/io/robot_yaml.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "yaml_helpers.hpp"

namespace flatnav {
namespace {

struct Field {
  const char* key;
  double RobotModel::*member;
};

constexpr Field kFields[] = {
    {"ball_radius_m", &RobotModel::ball_radius_m},
    {"ball_mass_kg", &RobotModel::ball_mass_kg},
    {"ball_inertia_kgm2", &RobotModel::ball_inertia_kgm2},
    {"body_mass_kg", &RobotModel::body_mass_kg},
    {"body_inertia_kgm2", &RobotModel::body_inertia_kgm2},
    {"body_com_height_m", &RobotModel::body_com_height_m},
    {"gravity_mps2", &RobotModel::gravity_mps2},
    {"footprint_radius_m", &RobotModel::footprint_radius_m},
    {"lean_limit_rad", &RobotModel::lean_limit_rad},
    {"emergency_lean_limit_rad", &RobotModel::emergency_lean_limit_rad},
    {"speed_limit_mps", &RobotModel::speed_limit_mps},
    {"control_rate_hz", &RobotModel::control_rate_hz},
    {"viscous_friction_nms", &RobotModel::viscous_friction_nms},
    {"coulomb_friction_nm", &RobotModel::coulomb_friction_nm},
    {"height_m", &RobotModel::height_m},
    {"max_torque_nm", &RobotModel::max_torque_nm},
    {"balancer_bandwidth_radps", &RobotModel::balancer_bandwidth_radps},
    {"position_bandwidth_radps", &RobotModel::position_bandwidth_radps},
    {"position_damping_ratio", &RobotModel::position_damping_ratio},
    {"inverse_dynamics_bandwidth_radps", &RobotModel::inverse_dynamics_bandwidth_radps},
    {"torque_feedforward", &RobotModel::torque_feedforward},
    {"lqr_position_m", &RobotModel::lqr_position_m},
    {"lqr_velocity_mps", &RobotModel::lqr_velocity_mps},
    {"lqr_lean_rad", &RobotModel::lqr_lean_rad},
    {"lqr_lean_rate_radps", &RobotModel::lqr_lean_rate_radps},
    {"lqr_torque_nm", &RobotModel::lqr_torque_nm},
};

/// Reads `<base>_rad` or `<base>_deg` (not both) into the radian member.
void read_angle(const YAML::Node& root, const std::string& base, double RobotModel::*member, RobotModel& model,
                const std::string& source) {
  const auto rad = io::optional_number(root, (base + "_rad").c_str(), source, "");
  const auto deg = io::optional_number(root, (base + "_deg").c_str(), source, "");
  if (rad && deg) throw InputError(source, "give " + base + "_rad or " + base + "_deg, not both");
  if (rad) model.*member = *rad;
  if (deg) model.*member = *deg * M_PI / 180.0;
}

/// The message with each lean-limit key spelt as the file spells it (a limit given in degrees is
/// reported under its _deg key).
std::string spelt_as_in_file(std::string message, const YAML::Node& root) {
  for (const char* base : {"emergency_lean_limit", "lean_limit"}) {
    const std::string rad = std::string(base) + "_rad", deg = std::string(base) + "_deg";
    if (!root[deg].IsDefined()) continue;
    for (std::size_t at = message.find(rad); at != std::string::npos; at = message.find(rad, at + deg.size())) {
      const bool inside_longer =
          at >= 10 && message.compare(at - 10, 10, "emergency_") == 0 && std::string(base) == "lean_limit";
      if (!inside_longer) message.replace(at, rad.size(), deg);
    }
  }
  return message;
}

}  // namespace

RobotModel parse_robot_yaml(const std::string& text, const std::string& source) {
  return io::guard_yaml(source, [&] {
    const YAML::Node root = io::parse_yaml_map(text, source);
    io::reject_unknown_keys(root,
                            {"name",
                             "ball_radius_m",
                             "ball_mass_kg",
                             "ball_inertia_kgm2",
                             "body_mass_kg",
                             "body_inertia_kgm2",
                             "body_com_height_m",
                             "gravity_mps2",
                             "footprint_radius_m",
                             "lean_limit_rad",
                             "lean_limit_deg",
                             "emergency_lean_limit_rad",
                             "emergency_lean_limit_deg",
                             "speed_limit_mps",
                             "control_rate_hz",
                             "viscous_friction_nms",
                             "coulomb_friction_nm",
                             "height_m",
                             "max_torque_nm",
                             "balancer_bandwidth_radps",
                             "position_bandwidth_radps",
                             "position_damping_ratio",
                             "inverse_dynamics_bandwidth_radps",
                             "torque_feedforward",
                             "lqr_position_m",
                             "lqr_velocity_mps",
                             "lqr_lean_rad",
                             "lqr_lean_rate_radps",
                             "lqr_torque_nm"},
                            source, "");
    RobotModel model;
    for (const Field& field : kFields) {
      const std::string key = field.key;
      if (key == "lean_limit_rad" || key == "emergency_lean_limit_rad") continue;
      const YAML::Node node = root[field.key];
      if (!node.IsDefined()) continue;
      if (node.IsNull()) throw InputError(source, key + " has no value");
      model.*field.member = io::to_finite_number(node, source, key);
    }
    read_angle(root, "lean_limit", &RobotModel::lean_limit_rad, model, source);
    read_angle(root, "emergency_lean_limit", &RobotModel::emergency_lean_limit_rad, model, source);
    if (const Validation v = model.validate(); !v.valid()) {
      throw InputError(source, spelt_as_in_file(v.problem, root));
    }
    return model;
  });
}

RobotModel read_robot_yaml(const std::string& path) { return parse_robot_yaml(io::read_text_file(path), path); }

std::string first_differing_key(const RobotModel& a, const RobotModel& b) {
  for (const Field& field : kFields) {
    const double x = a.*field.member, y = b.*field.member;
    if (std::abs(x - y) > 1e-12 * std::max({1.0, std::abs(x), std::abs(y)})) return field.key;
  }
  return {};
}

std::string robot_to_yaml(const RobotModel& model) {
  std::ostringstream out;
  out << "{";
  bool first = true;
  for (const Field& field : kFields) {
    out << (first ? "" : ", ") << field.key << ": " << io::format_number(model.*field.member);
    first = false;
  }
  out << "}";
  return out.str();
}

Robot load_robot(const std::string& path) { return Robot(path.empty() ? RobotModel{} : read_robot_yaml(path)); }

}  // namespace flatnav
