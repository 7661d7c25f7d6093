#pragma once
// Keyframes: what a user asks of the trajectory at given instants, per axis,
// with any value left free. Turned into the QP's conditions here.

#include <array>
#include <optional>

#include "flatnav/primitives/segment_qp.hpp"

namespace flatnav {

/// Values fixed on one axis at one keyframe; std::nullopt is free.
struct KeyframeAxis {
  std::optional<double> x_m;
  std::optional<double> v_mps;
  std::optional<double> lean_rad;
  std::optional<double> lean_rate_radps;
  std::optional<double> lean_accel_radps2;
};

struct Keyframe {
  double t_s = 0.0;
  std::array<KeyframeAxis, 2> axes;  ///< [x axis, y axis]
};

/// Adds one keyframe axis' fixed values as conditions at unit time s. False when the problem is full.
bool add_keyframe_conditions(const KeyframeAxis& axis, double s, AxisProblem& problem);

/// The two-keyframe segment problem: `from` at s = 0, `to` at s = 1.
[[nodiscard]] PlanarProblem planar_problem(const Keyframe& from, const Keyframe& to);

/// A keyframe that fixes the whole state of both axes.
[[nodiscard]] Keyframe keyframe_at_state(double t_s, const PlanarState& state);

}  // namespace flatnav
