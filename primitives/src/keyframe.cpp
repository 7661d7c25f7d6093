#include "flatnav/primitives/keyframe.hpp"

namespace flatnav {

bool add_keyframe_conditions(const KeyframeAxis& axis, double s, AxisProblem& problem) {
  const std::pair<Quantity, const std::optional<double>*> fields[] = {
      {Quantity::kPosition, &axis.x_m},
      {Quantity::kVelocity, &axis.v_mps},
      {Quantity::kLean, &axis.lean_rad},
      {Quantity::kLeanRate, &axis.lean_rate_radps},
      {Quantity::kLeanAccel, &axis.lean_accel_radps2},
  };
  for (const auto& [quantity, value] : fields) {
    if (value->has_value() && !problem.add({s, false, quantity, {}, **value})) return false;
  }
  return true;
}

PlanarProblem planar_problem(const Keyframe& from, const Keyframe& to) {
  PlanarProblem problem;
  add_keyframe_conditions(from.axes[0], 0.0, problem.x);
  add_keyframe_conditions(to.axes[0], 1.0, problem.x);
  add_keyframe_conditions(from.axes[1], 0.0, problem.y);
  add_keyframe_conditions(to.axes[1], 1.0, problem.y);
  return problem;
}

Keyframe keyframe_at_state(double t_s, const PlanarState& state) {
  auto full = [](const AxisState& s) {
    return KeyframeAxis{s.x_m, s.v_mps, s.lean_rad, s.lean_rate_radps, s.lean_accel_radps2};
  };
  return {t_s, {full(state.x), full(state.y)}};
}

}  // namespace flatnav
