#pragma once
// Maxima of combined (2-D) quantities over a planar segment: the lean
// sqrt(lean_x^2 + lean_y^2) and the speed sqrt(vx^2 + vy^2). Both are norms of
// a 2-D polynomial curve on unit time. The maximum is found without sampling:
// |p|^2 in the Bernstein basis bounds itself on every piece of [0, 1], and the
// signs of its coefficients' differences bound how often its derivative
// changes sign there. Pieces below the best value found are dropped, a piece
// with one peak is refined by Newton steps on the derivative (bisection where
// a step would leave it), and any other piece is halved.

#include <array>

#include "flatnav/primitives/segment.hpp"

namespace flatnav {

/// A 2-D polynomial curve on unit time, degree <= 9 per component.
struct PlanarPolynomial {
  std::array<double, kNumCoefficients> x{};
  std::array<double, kNumCoefficients> y{};
};

/// max over s in [0, 1] of |(x(s), y(s))|. It errs high, not low: never below the maximum by more
/// than 1e-13 of it (plus the rounding of evaluating the curve); above it by rounding, or on strongly
/// oscillating curves (Chebyshev-like) by up to about 1e-8 of it. NaN if a coefficient is NaN.
[[nodiscard]] double max_norm(const PlanarPolynomial& curve);

/// The lean (S''/g) of both axes as a unit-time curve, rad.
[[nodiscard]] PlanarPolynomial lean_curve(const PlanarSegment& segment, double gravity_mps2);

/// The ball velocity (r/lambda1)(S' + (lambda1 - lambda2) S'''/g) of both axes as a unit-time curve, m/s.
[[nodiscard]] PlanarPolynomial velocity_curve(const PlanarSegment& segment, const FlatConstants& k);

/// Maximum combined lean over the segment, rad.
[[nodiscard]] double max_combined_lean_rad(const PlanarSegment& segment, double gravity_mps2);

/// Maximum speed of the ball over the segment, m/s.
[[nodiscard]] double max_speed_mps(const PlanarSegment& segment, const FlatConstants& k);

}  // namespace flatnav
