#include "flatnav/primitives/robot_model.hpp"

#include <cmath>
#include <cstddef>
#include <string>
#include <utility>

namespace flatnav {
namespace {

std::string check_positive(const char* name, double value) {
  if (!std::isfinite(value)) return std::string(name) + " must be a finite number";
  if (value <= 0.0) return std::string(name) + " must be positive";
  return {};
}

std::string check_non_negative(const char* name, double value) {
  if (!std::isfinite(value)) return std::string(name) + " must be a finite number";
  if (value < 0.0) return std::string(name) + " must not be negative";
  return {};
}

/// The first field of the table that `check` finds wrong (its message), or empty.
template <std::size_t N, typename Check>
std::string first_wrong(const std::pair<const char*, double> (&fields)[N], Check check) {
  for (const auto& [name, value] : fields) {
    if (std::string error = check(name, value); !error.empty()) return error;
  }
  return {};
}

}  // namespace

Validation RobotModel::validate() const { return Validation::from_problem(first_problem()); }

std::string RobotModel::first_problem() const {
  const std::pair<const char*, double> positives[] = {
      {"ball_radius_m", ball_radius_m},
      {"ball_mass_kg", ball_mass_kg},
      {"body_mass_kg", body_mass_kg},
      {"body_com_height_m", body_com_height_m},
      {"gravity_mps2", gravity_mps2},
      {"footprint_radius_m", footprint_radius_m},
      {"lean_limit_rad", lean_limit_rad},
      {"emergency_lean_limit_rad", emergency_lean_limit_rad},
      {"speed_limit_mps", speed_limit_mps},
      {"control_rate_hz", control_rate_hz},
      {"height_m", height_m},
      {"max_torque_nm", max_torque_nm},
      {"balancer_bandwidth_radps", balancer_bandwidth_radps},
      {"position_bandwidth_radps", position_bandwidth_radps},
      {"position_damping_ratio", position_damping_ratio},
      {"inverse_dynamics_bandwidth_radps", inverse_dynamics_bandwidth_radps},
      {"lqr_position_m", lqr_position_m},
      {"lqr_velocity_mps", lqr_velocity_mps},
      {"lqr_lean_rad", lqr_lean_rad},
      {"lqr_lean_rate_radps", lqr_lean_rate_radps},
      {"lqr_torque_nm", lqr_torque_nm},
  };
  if (std::string error = first_wrong(positives, check_positive); !error.empty()) return error;
  const std::pair<const char*, double> non_negatives[] = {
      {"ball_inertia_kgm2", ball_inertia_kgm2},
      {"body_inertia_kgm2", body_inertia_kgm2},
      {"viscous_friction_nms", viscous_friction_nms},
      {"coulomb_friction_nm", coulomb_friction_nm},
  };
  if (std::string error = first_wrong(non_negatives, check_non_negative); !error.empty()) return error;
  if (!std::isfinite(torque_feedforward) || torque_feedforward < 0.0 || torque_feedforward > 1.0) {
    return "torque_feedforward must be a number from 0 to 1";
  }
  // The small-angle model and the flat map break down long before 90 degrees.
  if (lean_limit_rad >= M_PI / 4) return "lean_limit_rad must be below 45 degrees";
  if (emergency_lean_limit_rad >= M_PI / 4) return "emergency_lean_limit_rad must be below 45 degrees";
  if (emergency_lean_limit_rad < lean_limit_rad) return "emergency_lean_limit_rad must not be below lean_limit_rad";
  // The controller cannot run faster than the 2 kHz physics it drives (nor allocate without bound).
  if (control_rate_hz > 2000.0) return "control_rate_hz must not exceed 2000 (the simulation's physics rate)";
  const FlatConstants k = flat_constants(*this);
  // A body too light or too low against its ball barely leans: the flat map degenerates.
  if (k.alpha > 1000.0 * k.beta) {
    return "body_mass_kg x body_com_height_m is too small against the ball (alpha/beta > 1000): the flat output is "
           "ill-conditioned";
  }
  // The mass matrix must be positive definite, else the planar model has no dynamics.
  if (!(k.alpha * k.gamma > k.beta * k.beta * (1.0 + 1e-12))) {
    return "alpha*gamma <= beta^2: the mass matrix is not positive definite (add ball or body inertia)";
  }
  return {};
}

FlatConstants flat_constants(const RobotModel& m) {
  FlatConstants k;
  const double r = m.ball_radius_m;
  const double l = m.body_com_height_m;
  k.alpha = m.ball_inertia_kgm2 + (m.ball_mass_kg + m.body_mass_kg) * r * r;
  k.beta = m.body_mass_kg * r * l;
  k.gamma = m.body_inertia_kgm2 + m.body_mass_kg * l * l;
  k.lambda1 = r * (k.alpha / k.beta + 1.0);
  k.lambda2 = (r / k.beta) * (k.alpha + k.gamma + 2.0 * k.beta);
  k.radius_m = r;
  k.gravity_mps2 = m.gravity_mps2;
  return k;
}

}  // namespace flatnav
